#include "case/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "case/ensemble.hpp"
#include "case/plot_case_py.hpp"
#include "case/results.hpp"
#include "io/python.hpp"

namespace claydem::cases {
namespace fs = std::filesystem;

CompressionIndices compression_indices(const Progress& pr, const Model& m) {
  std::vector<double> target, sigma, e, theory_sigma, theory_e;
  for (const auto& q : pr.stages) {
    target.push_back(q.record.target_pa);
    sigma.push_back(q.record.sigma_v_pa);
    e.push_back(q.record.void_ratio);
  }
  for (const auto& p : m.theory) {
    theory_sigma.push_back(p.sigma_v_pa);
    theory_e.push_back(p.void_ratio);
  }
  CompressionIndices c;
  c.dem = compression_index(target, sigma, e);
  c.theory = compression_index(theory_sigma, theory_sigma, theory_e);
  for (double t : target) {  // the loading branch: up to the first decrease
    if (t < c.hi_pa) break;
    if (c.lo_pa == 0.0) c.lo_pa = t;
    c.hi_pa = t;
  }
  c.own_dem = compression_index(target, sigma, e, c.lo_pa, c.hi_pa);
  c.own_theory = compression_index(theory_sigma, theory_sigma, theory_e, c.lo_pa, c.hi_pa);
  return c;
}

namespace {

// The sample's fingerprint as 16 hex digits (empty for a run begun before there was one).
std::string sample_text(const Progress& pr) {
  return pr.sample_hash == 0 ? std::string() : fmt::format("{:016x}", pr.sample_hash);
}

// The fluid, surface, law, platelets (and the sample's fingerprint), stages and wall time, and
// the e-log p figure.
std::string summary_table(const std::string& dir, const CaseSpec& spec, const Model& m,
                          const Progress& pr, const dem::World* w, bool complete) {
  int converged = 0;
  for (const auto& s : pr.stages) converged += s.record.converged;
  const std::string sample = sample_text(pr);
  std::string r =
      fmt::format("# {}{}\n\n", spec.title, spec.variant.empty() ? "" : " (" + spec.variant + ")");
  r += complete ? "" : "**Unfinished run**: the stages below are those completed so far.\n\n";
  r += fmt::format(
      "| | |\n|---|---|\n| fluid | {} mol/L, eps_r {:g}, {:g} K |\n| Debye length | {:.4g} nm |\n"
      "| surface | {} |\n| double-layer law | {} |\n| platelets | {} ({}), t = {:.4g} nm{} |\n"
      "| stages | {} of {} run, {} converged |\n| wall time | {:.1f} s |\n\n",
      spec.fluid.electrolyte.find(':') == std::string::npos
          ? fmt::format("{} {:g}", spec.fluid.electrolyte, spec.fluid.concentration_mol_per_l)
          : spec.fluid.electrolyte,
      spec.fluid.eps_r, spec.fluid.temperature_k, m.fluid.debye_length_m() * 1e9,
      m.surface.describe(), m.law_description, w ? w->platelets().size() : 0,
      name(spec.sample.generation), spec.clay.thickness_m * 1e9,
      sample.empty() ? "" : ", sample " + sample, pr.stages.size(),
      spec.stages_pa.size(), converged, pr.wall_s);
  if (fs::exists(dir + "/e_logp.png")) r += "![e-log p](e_logp.png)\n\n";
  return r;
}

std::string stage_table(const Model& m, const Progress& pr) {
  std::string r =
      "| stage | sigma_v kPa | e (DEM) | e (theory) | K0 | Z | S | contact share | converged "
      "| steps |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : pr.stages) {
    const auto& q = s.record;
    r += fmt::format(
        "| {} | {:.4g} | {:.4g} | {:.4g} | {:.3f} | {:.2f} | {:.3f} | {:.3f} | {} | {} |\n",
        q.stage + 1, q.sigma_v_pa / 1e3, q.void_ratio, m.theory[q.stage].void_ratio,
        q.k0(), q.coordination, q.order_parameter, q.contact_share,
        q.converged ? "yes" : "**no**", q.steps);
  }
  return r;
}

std::string compression_line(const Model& m, const Progress& pr) {
  const CompressionIndices cc = compression_indices(pr, m);
  std::string r = fmt::format(
      "\nCompression index Cc over 100-1000 kPa: DEM {}, parallel-plate theory {}",
      std::isfinite(cc.dem) ? fmt::format("{:.3f}", cc.dem) : "n/a (fewer than two stages there)",
      std::isfinite(cc.theory) ? fmt::format("{:.3f}", cc.theory) : "n/a");
  if (cc.own_range()) {
    r += fmt::format("; over this run's loading stages, {:g}-{:g} kPa: DEM {:.3f}, theory {:.3f}",
                     cc.lo_pa / 1e3, cc.hi_pa / 1e3, cc.own_dem, cc.own_theory);
  }
  return r + ".\n\n";
}

// What the double layer's cutoff drops, and what it was measured to cost.
std::string cutoff_paragraph(const CaseSpec& spec, const Progress& pr) {
  std::string r;
  if (!pr.stages.empty() && spec.double_layer.law != Law::none) {
    double worst = 0.0, cost = 0.0, reference = 0.0;
    int measured = 0;
    for (const auto& s : pr.stages) {
      worst = std::max(worst, s.record.cutoff_pressure_pa / s.record.target_pa);
      if (std::isfinite(s.record.cutoff_stress_error)) {
        cost = std::max(cost, std::abs(s.record.cutoff_stress_error));
        reference = std::max(reference, s.record.cutoff_reference_pressure_pa / s.record.target_pa);
        ++measured;
      }
    }
    const int count = static_cast<int>(pr.stages.size());
    r += fmt::format(
        "Double-layer cutoff: gaps whose pressure is below {:g} of the stage stress are "
        "dropped (at most {:.3g} of sigma_v per dropped gap; the half-gap where it cuts is in "
        "stages.csv). ",
        spec.double_layer.cutoff_pressure_fraction, worst);
    if (measured == 0) {
      r += "What it cost was not measured (the periodic cell allows no wider cutoff, or the run "
           "predates the measurement).\n\n";
    } else {
      r += fmt::format(
          "What it cost, at the end of {} of {} stages: cutting instead where Pi falls to at "
          "most {:.3g} of sigma_v (a tenth of the cutoff's pressure, or as far as the periodic "
          "cell allows) changes the double layer's sigma_yy by at most {:.2g} of sigma_v "
          "(`cutoff_stress_error` and `cutoff_reference_pressure_kPa` in stages.csv).\n\n",
          measured, count, reference, cost);
    }
  }
  return r;
}

// The double layer's quadrature error against the reference panels, over the stages.
std::string quadrature_paragraph(const CaseSpec& spec, const Progress& pr) {
  std::string r;
  if (!pr.stages.empty() && pr.stages.front().record.quadrature_reference_panels > 0) {
    double stress = 0.0, force = 0.0;
    for (const auto& s : pr.stages) {
      stress = std::max(stress, std::abs(s.record.quadrature_stress_error));
      force = std::max(force, s.record.quadrature_force_error);
    }
    r += fmt::format(
        "Double-layer quadrature ({}; docs/numerics.md, \"Quadrature error\"): "
        "against {} panels, its share of sigma_v is off by at most {:.2g} of sigma_v and its "
        "forces on the platelets by {:.2g} of sigma_v x mean length (rms) over the stages; per "
        "stage in stages.csv.{}\n\n",
        spec.double_layer.quadrature == dem::DoubleLayer::Quadrature::pieces
            ? std::string("exact pieces")
            : fmt::format("{} panels per face", spec.double_layer.panels),
        pr.stages.front().record.quadrature_reference_panels, stress, force,
        stress > 0.01
            ? " **More than 1 % of the stress: use `double_layer.quadrature = \"pieces\"` "
              "or more `double_layer.panels`.**"
            : "");
  }
  return r;
}

}  // namespace

std::string report_text(const std::string& dir, const CaseSpec& spec, const Model& m,
                        const Progress& pr, const dem::World* w, bool complete,
                        const std::vector<int>& pictures) {
  std::string r = summary_table(dir, spec, m, pr, w, complete);
  r += stage_table(m, pr);
  r += compression_line(m, pr);
  r += cutoff_paragraph(spec, pr);
  r += quadrature_paragraph(spec, pr);
  for (int k : pictures) r += fmt::format("![stage {0}](config_stage_{0:03d}.png)\n", k);
  r += "\nFiles: `e_logp.csv`, `stages.csv` (every recorded quantity per stage), `theory.csv`, "
       "`results.h5` (configuration, stage table, face-gap distributions, snapshots, PB table), "
       "`results.xdmf` (open in ParaView), `run.log`.\n";
  return r;
}


namespace {

std::string sweep_csv_text(const std::vector<CaseSpec>& variants, const std::vector<Model>& models,
                           const std::vector<std::string>& names,
                           const std::vector<std::optional<Progress>>& runs) {
  std::string t = "variant";
  for (const auto& kv : variants.front().swept) t += "," + kv.first;
  t += ",stage,sigma_v_kPa,void_ratio,converged,void_ratio_theory,K0,coordination,order_parameter,"
       "sample\n";
  for (size_t k = 0; k < variants.size(); ++k) {
    if (!runs[k]) continue;
    for (const auto& s : runs[k]->stages) {
      t += csv_field(names[k]);
      for (const auto& kv : variants[k].swept) {
        t += ',';
        t += csv_field(kv.second);
      }
      t += fmt::format(",{},{},{},{},{},{},{},{},{}\n", s.record.stage + 1,
                       num(s.record.sigma_v_pa / 1e3), num(s.record.void_ratio),
                       s.record.converged ? "true" : "false",
                       num(models[k].theory[s.record.stage].void_ratio),
                       num(s.record.k0()), num(s.record.coordination),
                       num(s.record.order_parameter), sample_text(*runs[k]));
    }
  }
  return t;
}

std::string sweep_report_text(const std::string& out, const std::vector<CaseSpec>& variants,
                              const std::vector<Model>& models,
                              const std::vector<std::string>& names,
                              const std::vector<std::optional<Progress>>& runs) {
  std::string r = fmt::format("# {}: sweep of {} variants\n\n{}", variants.front().title,
                              variants.size(),
                              fs::exists(out + "/e_logp.png") ? "![e-log p](e_logp.png)\n\n" : "");
  r += "| variant | stages converged | Cc 100-1000 kPa (DEM) | Cc (theory) | report |\n"
       "|---|---|---|---|---|\n";
  for (size_t k = 0; k < variants.size(); ++k) {
    const CaseSpec& v = variants[k];
    if (!runs[k]) {
      r += fmt::format("| {} | not run | | | |\n", v.variant);
      continue;
    }
    int conv = 0;
    for (const auto& q : runs[k]->stages) conv += q.record.converged;
    const CompressionIndices cc = compression_indices(*runs[k], models[k]);
    // n/a over 100-1000 kPa: the run's own loading range beside it
    auto cell = [&](double in_range, double own) {
      return (std::isfinite(in_range) ? num(in_range) : "n/a") +
             (cc.own_range()
                  ? fmt::format(" ({:g}-{:g} kPa: {:.4g})", cc.lo_pa / 1e3, cc.hi_pa / 1e3, own)
                  : "");
    };
    r += fmt::format("| {} | {} of {} | {} | {} | [report]({}/report.md) |\n", v.variant, conv,
                     v.stages_pa.size(), cell(cc.dem, cc.own_dem), cell(cc.theory, cc.own_theory),
                     names[k]);
  }
  return r;
}

}  // namespace

void write_sweep_outputs(const std::string& out, const std::vector<CaseSpec>& variants,
                         const std::vector<Model>& models,
                         const std::vector<std::string>& names,
                         const std::vector<std::optional<Progress>>& runs) {
  const CaseSpec& first = variants.front();
  write_text(out + "/sweep.csv", sweep_csv_text(variants, models, names, runs));
  // A sweep over the seed: its ensembles' statistics (and the plot draws their means).
  const std::vector<Ensemble> ensembles = ensembles_of(variants, runs);
  std::error_code ec;
  if (ensembles.empty()) {
    fs::remove(out + "/ensemble.csv", ec);
  } else {
    write_text(out + "/ensemble.csv", ensemble_csv_text(ensembles));
  }
  fs::remove(out + "/e_logp.png", ec);
  if (first.output.plots) {
    io::run_python_plot(kPlotCaseScript,
                        {"sweep", out, first.title, first.output.experimental_csv, ""},
                        "matplotlib, h5py");
  }
  // (appended, not "\n" + text: that form trips a false -Wrestrict in GCC 12's string code)
  std::string report = sweep_report_text(out, variants, models, names, runs);
  if (!ensembles.empty()) report.append("\n").append(ensemble_report_text(ensembles));
  write_text(out + "/report.md", report);
}

}  // namespace claydem::cases
