#include "case/ensemble.hpp"

#include <fmt/format.h>
#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>

#include "case/results.hpp"
#include "core/error.hpp"
#include "io/csv.hpp"

namespace claydem::cases {

namespace {
constexpr const char* kSeedKey = "sample.seed";

// The secant slope -(e_k - e_{k-1}) / log10(sigma_k / sigma_{k-1}), NaN at the first stage.
double secant_cc(const std::vector<StageResult>& s, size_t k) {
  if (k == 0 || k >= s.size()) return NAN;
  const auto& a = s[k - 1].record;
  const auto& b = s[k].record;
  return -(b.void_ratio - a.void_ratio) / std::log10(b.sigma_v_pa / a.sigma_v_pa);
}

// The swept keys of a variant other than the seed, as "leaf=value,...".
std::string group_of(const CaseSpec& v) {
  std::string g;
  for (const auto& [path, value] : v.swept) {
    if (path == kSeedKey) continue;
    if (!g.empty()) g += ',';
    g += path.substr(path.rfind('.') + 1);
    g += '=';
    g += value;
  }
  return g;
}

// A number of ensemble.csv or compare's CSV: 10 significant digits, "nan" where not finite.
std::string full(double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : "nan"; }

std::string interval_text(const Summary& s) {
  if (s.n == 0) return "n/a";
  if (!std::isfinite(s.lo)) return fmt::format("{:.4g}", s.mean);
  return fmt::format("{:.4g} [{:.4g}, {:.4g}]", s.mean, s.lo, s.hi);
}
}  // namespace

double student_t975(int df) {
  if (df < 1) return NAN;
  return gsl_cdf_tdist_Pinv(0.975, static_cast<double>(df));
}

Summary summarize(const std::vector<double>& x) {
  Summary s;
  double sum = 0.0;
  for (double v : x) {
    if (!std::isfinite(v)) continue;
    sum += v;
    ++s.n;
  }
  if (s.n == 0) return s;
  s.mean = sum / s.n;
  if (s.n < 2) return s;
  double ss = 0.0;
  for (double v : x) {
    if (std::isfinite(v)) ss += (v - s.mean) * (v - s.mean);
  }
  s.sd = std::sqrt(ss / (s.n - 1));
  s.se = s.sd / std::sqrt(static_cast<double>(s.n));
  const double half = student_t975(s.n - 1) * s.se;
  s.lo = s.mean - half;
  s.hi = s.mean + half;
  return s;
}

std::vector<Ensemble> ensembles_of(const std::vector<CaseSpec>& variants,
                                   const std::vector<std::optional<Progress>>& runs) {
  std::vector<Ensemble> out;
  if (variants.empty()) return out;
  const auto& swept = variants.front().swept;
  if (std::none_of(swept.begin(), swept.end(),
                   [](const auto& kv) { return kv.first == kSeedKey; })) {
    return out;
  }
  // Groups in the order of their first variant.
  std::vector<std::string> groups;
  std::map<std::string, std::vector<size_t>> members;
  for (size_t k = 0; k < variants.size(); ++k) {
    const std::string g = group_of(variants[k]);
    if (!members.count(g)) groups.push_back(g);
    members[g].push_back(k);
  }
  for (const auto& g : groups) {
    Ensemble ens;
    ens.group = g;
    size_t stages = 0;
    for (size_t k : members[g]) {
      if (!runs[k]) continue;
      ens.seeds.push_back(variants[k].sample.seed);
      stages = std::max(stages, runs[k]->stages.size());
    }
    for (size_t i = 0; i < stages; ++i) {
      EnsembleStage st;
      st.stage = static_cast<int>(i) + 1;
      std::vector<double> e, k0, cc, sigma;
      for (size_t k : members[g]) {
        if (!runs[k] || runs[k]->stages.size() <= i) continue;
        const auto& r = runs[k]->stages[i].record;
        st.target_kpa = r.target_pa / 1e3;
        ++st.seeds;
        st.converged += r.converged;
        e.push_back(r.void_ratio);
        sigma.push_back(r.sigma_v_pa / 1e3);
        k0.push_back(r.k0());
        cc.push_back(secant_cc(runs[k]->stages, i));
      }
      st.sigma_v_kpa = summarize(sigma).mean;
      st.void_ratio = summarize(e);
      st.k0 = summarize(k0);
      st.cc = summarize(cc);
      ens.stages.push_back(st);
    }
    out.push_back(std::move(ens));
  }
  return out;
}

std::string ensemble_csv_text(const std::vector<Ensemble>& ensembles) {
  std::string t =
      "group,stage,target_kPa,sigma_v_kPa_mean,seeds,converged,void_ratio_mean,void_ratio_sd,void_ratio_se,"
      "void_ratio_ci95_lo,void_ratio_ci95_hi,K0_mean,K0_ci95_lo,K0_ci95_hi,Cc_mean,Cc_ci95_lo,"
      "Cc_ci95_hi\n";
  const auto g = full;
  for (const auto& ens : ensembles) {
    for (const auto& s : ens.stages) {
      t += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                       csv_field(ens.group), s.stage, num(s.target_kpa), g(s.sigma_v_kpa), s.seeds, s.converged, g(s.void_ratio.mean),
                       g(s.void_ratio.sd), g(s.void_ratio.se), g(s.void_ratio.lo),
                       g(s.void_ratio.hi), g(s.k0.mean), g(s.k0.lo), g(s.k0.hi), g(s.cc.mean),
                       g(s.cc.lo), g(s.cc.hi));
    }
  }
  return t;
}

std::string ensemble_report_text(const std::vector<Ensemble>& ensembles) {
  std::string r =
      "## Ensembles\n\n"
      "The variants that differ only in `sample.seed`, per stage: mean, standard deviation (SD) "
      "and standard error (SE) of e, and means with their 95 % Student-t intervals "
      "[low, high] (ensemble.csv has every number). Cc is the secant slope from the previous "
      "stage, -de / dlog10(sigma_v).\n\n";
  for (const auto& ens : ensembles) {
    std::string seeds;
    for (unsigned s : ens.seeds) seeds += (seeds.empty() ? "" : ", ") + std::to_string(s);
    r += fmt::format("### {}{} seeds ({})\n\n", ens.group.empty() ? "" : ens.group + ": ",
                     ens.seeds.size(), seeds);
    r += "| stage | target (kPa) | seeds (converged) | e mean | SD | SE | e, 95 % interval | "
         "K0 | Cc |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& s : ens.stages) {
      const Summary& e = s.void_ratio;
      r += fmt::format("| {} | {:g} | {} ({}) | {:.5g} | {} | {} | {} | {} | {} |\n", s.stage,
                       s.target_kpa, s.seeds, s.converged, e.mean,
                       std::isfinite(e.sd) ? fmt::format("{:.3g}", e.sd) : "n/a",
                       std::isfinite(e.se) ? fmt::format("{:.3g}", e.se) : "n/a",
                       std::isfinite(e.lo) ? fmt::format("[{:.5g}, {:.5g}]", e.lo, e.hi) : "n/a",
                       interval_text(s.k0), s.stage == 1 ? "n/a" : interval_text(s.cc));
    }
    r += "\n";
  }
  return r;
}

namespace {

// One side of a comparison: by (seed text, stage), the selected variants' rows of a run.
struct SideRow {
  double e = 0.0, sigma_kpa = 0.0;
  bool converged = false;
  // K0, coordination and order parameter, where the sweep.csv has them (NaN otherwise)
  std::array<double, 3> fabric{NAN, NAN, NAN};
  std::string sample;  // the sample's fingerprint (empty where the sweep.csv has none)
};
constexpr std::array<const char*, 3> kFabricColumns{"K0", "coordination", "order_parameter"};
struct Side {
  std::string sweep_path;
  bool has_fabric = false;  // all of kFabricColumns (an earlier claydem wrote none)
  std::map<std::pair<std::string, int>, SideRow> rows;
};

// The swept columns of a sweep.csv (those before "stage") but the seed and `excluded`, joined
// by ", ": what an error names as the keys to select on.
std::string swept_keys(const io::CsvTable& t, const std::set<int>& excluded = {}) {
  std::string keys;
  for (size_t c = 1; c < t.header.size() && t.header[c] != "stage"; ++c) {
    if (t.header[c] != kSeedKey && !excluded.count(static_cast<int>(c))) {
      keys += (keys.empty() ? "" : ", ") + t.header[c];
    }
  }
  return keys;
}

Side read_side(const std::string& run, const std::vector<std::string>& select) {
  Side side;
  side.sweep_path = run + "/sweep.csv";
  const io::CsvTable t = io::read_csv(side.sweep_path);
  if (!t.has_column(kSeedKey)) {
    throw InputError(fmt::format(
        "{}: no column {}: compare needs a sweep over the seed (sample.seeds or a list of "
        "sample.seed)",
        side.sweep_path, kSeedKey));
  }
  // key=value filters on swept columns, named by their full path or their last part.
  std::vector<std::pair<int, std::string>> filters;
  std::set<int> filtered;
  for (const auto& s : select) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InputError(fmt::format("--select {}: give KEY=VALUE, for example inertial_number=0.05", s));
    }
    const std::string key = s.substr(0, eq), value = s.substr(eq + 1);
    int column = -1;
    for (size_t c = 1; c < t.header.size(); ++c) {
      const std::string& h = t.header[c];
      if (h == "stage") break;  // the swept columns come before it
      if (h == key || h.substr(h.rfind('.') + 1) == key) column = static_cast<int>(c);
    }
    if (column < 0 || t.header[column] == kSeedKey) {
      const std::string keys = swept_keys(t);
      throw InputError(fmt::format("--select {}: {} is not a swept key of {} (swept: {})", s, key,
                                   side.sweep_path, keys.empty() ? "only the seed" : keys));
    }
    filters.emplace_back(column, value);
    filtered.insert(column);
  }
  const int seed_col = t.column(kSeedKey), stage_col = t.column("stage"),
            e_col = t.column("void_ratio"), sigma_col = t.column("sigma_v_kPa"),
            converged_col = t.column("converged");
  const int sample_col = t.has_column("sample") ? t.column("sample") : -1;
  side.has_fabric = std::all_of(kFabricColumns.begin(), kFabricColumns.end(),
                                [&](const char* c) { return t.has_column(c); });
  std::array<int, 3> fabric_col{-1, -1, -1};
  if (side.has_fabric) {
    for (size_t i = 0; i < kFabricColumns.size(); ++i) fabric_col[i] = t.column(kFabricColumns[i]);
  }
  std::map<std::string, std::string> variant_of_seed;  // a seed must be one variant
  for (const auto& row : t.rows) {
    bool keep = true;
    for (const auto& [c, v] : filters) keep = keep && t.text(row, c) == v;
    if (!keep) continue;
    const std::string seed = t.text(row, seed_col);
    const std::string variant = t.text(row, 0);
    auto [it, fresh] = variant_of_seed.emplace(seed, variant);
    if (!fresh && it->second != variant) {
      throw InputError(fmt::format(
          "{}:{}: seed {} is in two variants ({} and {}): narrow the run to one ensemble with "
          "--select-a / --select-b KEY=VALUE on {}",
          side.sweep_path, row.line, seed, it->second, variant, swept_keys(t, filtered)));
    }
    const int stage = static_cast<int>(t.number(row, stage_col));
    const std::string& conv = t.text(row, converged_col);
    if (conv != "true" && conv != "false") t.fail(row, converged_col, "must be true or false");
    SideRow r;
    r.e = t.number(row, e_col);
    r.sigma_kpa = t.number(row, sigma_col);
    r.converged = conv == "true";
    for (size_t i = 0; i < fabric_col.size(); ++i) {
      if (fabric_col[i] >= 0) r.fabric[i] = t.number(row, fabric_col[i]);
    }
    if (sample_col >= 0) r.sample = t.text(row, sample_col);
    side.rows[{seed, stage}] = r;
  }
  if (side.rows.empty()) {
    throw InputError(fmt::format("{}: no rows{}", side.sweep_path,
                                 select.empty() ? "" : " match the selection"));
  }
  return side;
}

}  // namespace

Comparison compare_runs(const std::string& run_a, const std::vector<std::string>& select_a,
                        const std::string& run_b, const std::vector<std::string>& select_b,
                        const std::string& csv_path) {
  const Side a = read_side(run_a, select_a), b = read_side(run_b, select_b);
  // Per stage, the relative difference of every seed both hold.
  std::map<int, std::vector<double>> diff;
  std::map<int, std::vector<double>> ea, eb, sigma_a;
  // Per stage and fabric quantity: each side's values and the paired differences B - A.
  std::map<int, std::array<std::vector<double>, 3>> fa, fb, fd;
  std::map<int, int> converged;
  // Per stage, the seeds whose samples both sides name, and of those the ones that differ.
  std::map<int, int> samples_checked, samples_differ;
  std::set<std::string> seeds_checked, seeds_differ;
  std::string first_differ;
  for (const auto& [key, ra] : a.rows) {
    const auto it = b.rows.find(key);
    if (it == b.rows.end()) continue;
    const SideRow& rb = it->second;
    if (!ra.sample.empty() && !rb.sample.empty()) {
      ++samples_checked[key.second];
      seeds_checked.insert(key.first);
      if (ra.sample != rb.sample) {
        ++samples_differ[key.second];
        seeds_differ.insert(key.first);
        if (first_differ.empty()) {
          first_differ = fmt::format("seed {}: sample {} in A, {} in B", key.first, ra.sample,
                                     rb.sample);
        }
      }
    }
    diff[key.second].push_back((rb.e - ra.e) / ra.e);
    ea[key.second].push_back(ra.e);
    eb[key.second].push_back(rb.e);
    sigma_a[key.second].push_back(ra.sigma_kpa);
    converged[key.second] += ra.converged + rb.converged;
    for (size_t i = 0; i < kFabricColumns.size(); ++i) {
      fa[key.second][i].push_back(ra.fabric[i]);
      fb[key.second][i].push_back(rb.fabric[i]);
      fd[key.second][i].push_back(rb.fabric[i] - ra.fabric[i]);
    }
  }
  if (diff.empty()) {
    throw InputError(fmt::format("{} and {}: no seed and stage in common: compare pairs the "
                                 "runs of the same seed",
                                 a.sweep_path, b.sweep_path));
  }
  std::string md = fmt::format(
      "Paired comparison, B = {} against A = {}: per stage the relative difference "
      "(e_B - e_A) / e_A over the seeds both hold, its mean, SD, SE and 95 % Student-t "
      "interval, and the seeds that would bring that interval within +-1 % if the mean and SD "
      "stayed as measured.\n\n",
      run_b, run_a);
  Comparison out;
  if (!seeds_differ.empty()) {
    out.warning = fmt::format(
        "{} and {} placed different samples for {} of the {} seeds they both name ({}): their "
        "differences are between two samples of a seed, not one sample under two settings. A "
        "random sample's cell follows the stage list, so runs with different stages_kpa do not "
        "pair (docs/user-guide.md, \"Ensembles\")",
        a.sweep_path, b.sweep_path, seeds_differ.size(), seeds_checked.size(), first_differ);
    md += fmt::format("**Not paired by sample.** {}.\n\n", out.warning);
  } else if (seeds_checked.empty()) {
    md += "(The samples could not be checked: the sweep.csv of a run begun before claydem "
          "recorded its sample names none.)\n\n";
  } else {
    md += fmt::format("Each of the {} seeds placed the same sample in both runs (the sample "
                      "column of sweep.csv).\n\n",
                      seeds_checked.size());
  }
  md += "| stage | sigma_v of A (kPa) | seeds | stages converged | mean e A | mean e B | mean "
        "difference | SD | SE | 95 % interval | seeds for +-1 % |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::string csv =
      "stage,sigma_v_kPa_mean_a,seeds,converged,void_ratio_mean_a,void_ratio_mean_b,difference_mean,"
      "difference_sd,difference_se,difference_ci95_lo,difference_ci95_hi,seeds_for_1_percent,"
      "different_samples";
  for (const char* c : kFabricColumns) {
    csv += fmt::format(",{0}_mean_a,{0}_mean_b,{0}_difference_mean,{0}_difference_ci95_lo,"
                       "{0}_difference_ci95_hi",
                       c);
  }
  csv += "\n";
  const bool fabric = a.has_fabric && b.has_fabric;
  std::string fabric_md =
      "\nStress ratio and fabric over the same seeds: per stage each side's mean K0 = "
      "sigma_h / sigma_v, coordination Z (contacts per platelet) and orientation order parameter "
      "|<exp(2i theta)>| of the axes, and the mean paired difference B - A with its 95 % Student-t interval.\n\n"
      "| stage | K0 A | K0 B | K0 B - A | Z A | Z B | Z B - A | order A | order B | order B - A "
      "|\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  const auto g = full;
  double worst = 0.0;
  bool all_finite = true;
  for (const auto& [stage, d] : diff) {
    const Summary s = summarize(d);
    // The fewest n whose interval t975(n - 1) SD / sqrt(n) fits in 1 % less |mean|.
    std::string needed = "n/a";
    const double margin = 0.01 - std::abs(s.mean);
    if (!(margin > 0.0)) {
      needed = "none (|mean| >= 1 %)";
    } else if (std::isfinite(s.sd)) {
      for (int n = 2; n <= 100000; ++n) {
        if (student_t975(n - 1) * s.sd / std::sqrt(static_cast<double>(n)) <= margin) {
          needed = std::to_string(n);
          break;
        }
      }
    }
    const double mean_a = summarize(ea[stage]).mean, mean_b = summarize(eb[stage]).mean;
    const double sigma = summarize(sigma_a[stage]).mean;
    worst = std::max(worst, std::max(std::abs(s.lo), std::abs(s.hi)));
    all_finite = all_finite && std::isfinite(s.lo);
    md += fmt::format("| {} | {:.4g} | {} | {} of {} | {:.5g} | {:.5g} | {:+.2f} % | {} | {} | {} | {} |\n",
                      stage, sigma, s.n, converged[stage], 2 * s.n, mean_a, mean_b, 100 * s.mean,
                      std::isfinite(s.sd) ? fmt::format("{:.2f} %", 100 * s.sd) : "n/a",
                      std::isfinite(s.se) ? fmt::format("{:.2f} %", 100 * s.se) : "n/a",
                      std::isfinite(s.lo)
                          ? fmt::format("[{:+.2f} %, {:+.2f} %]", 100 * s.lo, 100 * s.hi)
                          : "n/a",
                      needed);
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}", stage, num(sigma), s.n,
                       converged[stage], g(mean_a),
                       g(mean_b), g(s.mean), g(s.sd), g(s.se), g(s.lo), g(s.hi),
                       csv_field(needed),
                       samples_checked.count(stage) ? std::to_string(samples_differ[stage])
                                                    : std::string("n/a"));
    fabric_md += fmt::format("| {} ", stage);
    for (size_t i = 0; i < kFabricColumns.size(); ++i) {
      const double ma = summarize(fa[stage][i]).mean, mb = summarize(fb[stage][i]).mean;
      const Summary d = summarize(fd[stage][i]);
      csv += fmt::format(",{},{},{},{},{}", g(ma), g(mb), g(d.mean), g(d.lo), g(d.hi));
      fabric_md += fmt::format(
          "| {:.4f} | {:.4f} | {:+.4f} {} ", ma, mb, d.mean,
          std::isfinite(d.lo) ? fmt::format("[{:+.4f}, {:+.4f}]", d.lo, d.hi) : "(no interval)");
    }
    csv += "\n";
    fabric_md += "|\n";
  }
  md += all_finite ? fmt::format("\nLargest |95 % bound| over the stages: {:.2f} % ({}within +-1 %).\n",
                                 100 * worst, worst <= 0.01 ? "" : "NOT ")
                   : "\nWith a single seed at some stage there is no interval there.\n";
  if (fabric) {
    md += fabric_md;
  } else {
    md += fmt::format("\n(No K0, coordination or order parameter: {} has no such columns; "
                      "a sweep.csv of an earlier claydem lacks them.)\n",
                      a.has_fabric ? b.sweep_path : a.sweep_path);
  }
  if (!csv_path.empty()) write_text(csv_path, csv);
  out.markdown = std::move(md);
  return out;
}

}  // namespace claydem::cases
