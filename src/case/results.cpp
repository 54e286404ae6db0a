#include "case/results.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <utility>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/hdf5.hpp"

namespace claydem::cases {
namespace fs = std::filesystem;

namespace {
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t k = static_cast<size_t>(pos);
  const double f = pos - k;
  return k + 1 < v.size() ? v[k] * (1 - f) + v[k + 1] * f : v[k];
}

}  // namespace

std::string num(double v) {
  return std::isfinite(v) ? fmt::format("{:.6g}", v) : "nan";
}

std::string csv_field(const std::string& v) {  // RFC 4180 quoting where needed
  if (v.find_first_of(",\"\n") == std::string::npos) return v;
  std::string q = "\"";
  for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

void write_text(const std::string& path, const std::string& text) {
  io::AtomicFile f(path);
  f.stream() << text;
  f.commit();
}

std::string e_logp_text(const Progress& pr) {
  std::string t = "stage,sigma_v_kPa,sigma_h_kPa,void_ratio,converged,target_kPa,K0\n";
  for (const auto& s : pr.stages) {
    const auto& r = s.record;
    t += fmt::format("{},{},{},{},{},{},{}\n", r.stage + 1, num(r.sigma_v_pa / 1e3),
                     num(r.sigma_h_pa / 1e3), num(r.void_ratio), r.converged ? "true" : "false",
                     num(r.target_pa / 1e3), num(r.k0()));
  }
  return t;
}

std::string stages_text(const Progress& pr, const Model& m) {
  std::string t =
      "stage,target_kPa,sigma_v_kPa,sigma_h_kPa,K0,void_ratio,void_ratio_theory,coordination,"
      "order_parameter,principal_angle_deg,contact_share,double_layer_share,face_gaps,"
      "face_gap_p10_nm,face_gap_median_nm,face_gap_p90_nm,cutoff_half_gap_nm,cutoff_pressure_kPa,"
      "steps,converged,unbalanced_force_ratio,kinetic_energy_ratio,wall_s,"
      "quadrature_reference_panels,quadrature_stress_error,quadrature_force_error,"
      "quadrature_torque_error,cutoff_stress_error,cutoff_reference_pressure_kPa,"
      "unbalanced_torque_ratio,max_force_ratio,void_ratio_drift\n";
  for (const auto& s : pr.stages) {
    const auto& r = s.record;
    t += fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},"
        "{},{}\n",
        r.stage + 1, num(r.target_pa / 1e3), num(r.sigma_v_pa / 1e3), num(r.sigma_h_pa / 1e3),
        num(r.k0()), num(r.void_ratio), num(m.theory[r.stage].void_ratio),
        num(r.coordination), num(r.order_parameter), num(r.principal_angle_rad * 180 / M_PI),
        num(r.contact_share), num(1.0 - r.contact_share), r.face_gaps_m.size(),
        num(quantile(r.face_gaps_m, 0.1) * 1e9), num(quantile(r.face_gaps_m, 0.5) * 1e9),
        num(quantile(r.face_gaps_m, 0.9) * 1e9), num(r.cutoff_half_gap_m * 1e9),
        num(r.cutoff_pressure_pa / 1e3), r.steps, r.converged ? "true" : "false",
        num(r.unbalanced_force_ratio), num(r.kinetic_energy_ratio), num(s.wall_s),
        r.quadrature_reference_panels, num(r.quadrature_stress_error),
        num(r.quadrature_force_error), num(r.quadrature_torque_error), num(r.cutoff_stress_error),
        num(r.cutoff_reference_pressure_pa / 1e3), num(r.unbalanced_torque_ratio),
        num(r.max_force_ratio), num(r.void_ratio_drift));
  }
  return t;
}

std::string theory_text(const Model& m, bool law_column) {
  std::string t = "stage,sigma_v_kPa,void_ratio,half_gap_nm";
  t += law_column ? ",void_ratio_case_law\n" : "\n";
  for (size_t k = 0; k < m.theory.size(); ++k) {
    const auto& p = m.theory[k];
    t += fmt::format("{},{},{},{}", k + 1, num(p.sigma_v_pa / 1e3), num(p.void_ratio),
                     num(p.half_gap_m * 1e9));
    t += law_column ? fmt::format(",{}\n", num(p.void_ratio_law)) : "\n";
  }
  return t;
}

namespace {

namespace h5 = io::h5;

void write_configuration(h5::Id f, const CaseSpec& spec, const Model& m) {
  const h5::Id cfg = h5::create_group(f, "configuration");
  h5::attribute(cfg, "case_toml", spec.source_text);
  h5::attribute(cfg, "variant", spec.variant);
  h5::attribute(cfg, "fluid", spec.fluid.electrolyte);
  h5::attribute(cfg, "double_layer_law", m.law_description);
  h5::attribute(cfg, "thickness_m", spec.clay.thickness_m);
  h5::attribute(cfg, "debye_length_m", m.fluid.debye_length_m());
  h5::close_group(cfg);
}

void write_stage_table(h5::Id f, const Progress& pr) {
  const h5::Id st = h5::create_group(f, "stages");
  constexpr int kColumns = 14;
  std::vector<double> cols[kColumns];
  for (const auto& s : pr.stages) {
    const auto& r = s.record;
    for (auto [k, v] :
         std::initializer_list<std::pair<int, double>>{{0, r.target_pa},
                                                       {1, r.sigma_v_pa},
                                                       {2, r.sigma_h_pa},
                                                       {3, r.void_ratio},
                                                       {4, r.coordination},
                                                       {5, r.order_parameter},
                                                       {6, r.contact_share},
                                                       {7, r.converged ? 1.0 : 0.0},
                                                       {8, static_cast<double>(r.steps)},
                                                       {9, r.quadrature_stress_error},
                                                       {10, r.quadrature_force_error},
                                                       {11, r.quadrature_torque_error},
                                                       {12, r.cutoff_stress_error},
                                                       {13, r.cutoff_reference_pressure_pa}})
      cols[k].push_back(v);
  }
  const char* names[kColumns] = {"target_pa",
                                 "sigma_v_pa",
                                 "sigma_h_pa",
                                 "void_ratio",
                                 "coordination",
                                 "order_parameter",
                                 "contact_share",
                                 "converged",
                                 "steps",
                                 "quadrature_stress_error",
                                 "quadrature_force_error",
                                 "quadrature_torque_error",
                                 "cutoff_stress_error",
                                 "cutoff_reference_pressure_pa"};
  for (int k = 0; k < kColumns; ++k) h5::write(st, names[k], cols[k]);
  const h5::Id gaps = h5::create_group(st, "face_gaps_m");
  for (const auto& s : pr.stages) {
    h5::write(gaps, fmt::format("stage_{:03d}", s.record.stage + 1), s.record.face_gaps_m);
  }
  h5::close_group(gaps);
  h5::close_group(st);
}

// The theory at the stages, and the pressure law the DEM used, sampled where it matters.
void write_theory(h5::Id f, const Model& m) {
  const h5::Id th = h5::create_group(f, "theory");
  std::vector<double> ts, te, td;
  for (const auto& p : m.theory) {
    ts.push_back(p.sigma_v_pa);
    te.push_back(p.void_ratio);
    td.push_back(p.half_gap_m);
  }
  h5::write(th, "sigma_v_pa", ts);
  h5::write(th, "void_ratio", te);
  h5::write(th, "half_gap_m", td);
  h5::close_group(th);
  const h5::Id pbg = h5::create_group(f, "pb_table");
  std::vector<double> hh, pe, pl;
  const double lo = m.exact->min_half_gap_m(), hi = std::min(m.exact->max_half_gap_m(), 2e-7);
  for (int k = 0; k <= 400; ++k) {
    const double h = lo * std::pow(hi / lo, k / 400.0);
    hh.push_back(h);
    pe.push_back(m.exact->pressure_pa(h));
    pl.push_back(m.law ? m.law->pressure_pa(h) : 0.0);
  }
  h5::write(pbg, "half_gap_m", hh);
  h5::write(pbg, "pressure_exact_pa", pe);
  h5::write(pbg, "pressure_case_law_pa", pl);
  h5::attribute(pbg, "law", m.law_description);
  h5::close_group(pbg);
}

void write_snapshots(h5::Id f, const CaseSpec& spec, const Progress& pr) {
  const h5::Id sn = h5::create_group(f, "snapshots");
  for (const auto& s : pr.snapshots) {
    const h5::Id g = h5::create_group(sn, fmt::format("stage_{:03d}", s.stage + 1));
    const size_t n = s.x.size();
    std::vector<double> ends(4 * n);
    std::vector<int> seg(2 * n);
    for (size_t i = 0; i < n; ++i) {
      const double c = std::cos(s.angle[i]) * 0.5 * s.length[i];
      const double d = std::sin(s.angle[i]) * 0.5 * s.length[i];
      ends[4 * i] = s.x[i] - c;
      ends[4 * i + 1] = s.y[i] - d;
      ends[4 * i + 2] = s.x[i] + c;
      ends[4 * i + 3] = s.y[i] + d;
      seg[2 * i] = static_cast<int>(2 * i);
      seg[2 * i + 1] = static_cast<int>(2 * i + 1);
    }
    h5::write(g, "endpoints_m", ends.data(), 2 * n, 2);
    h5::write(g, "segments", seg.data(), n, 2);
    h5::write(g, "x_m", s.x);
    h5::write(g, "y_m", s.y);
    h5::write(g, "angle_rad", s.angle);
    h5::write(g, "length_m", s.length);
    h5::write(g, "contacts", s.contacts.data(), s.contacts.size() / 2, 2);
    h5::attribute(g, "step", static_cast<double>(s.step));
    h5::attribute(g, "time_s", s.time_s);
    h5::attribute(g, "cell_width_m", s.width_m);
    h5::attribute(g, "cell_height_m", s.height_m);
    h5::attribute(g, "sigma_xx_pa", s.sigma_xx_pa);
    h5::attribute(g, "sigma_yy_pa", s.sigma_yy_pa);
    h5::attribute(g, "thickness_m", spec.clay.thickness_m);
    h5::close_group(g);
  }
  h5::close_group(sn);
}

// XDMF for ParaView: one grid per stage snapshot, the platelets as line segments.
std::string xdmf_text(const Progress& pr) {
  std::string x =
    "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    "  <Grid Name=\"platelets\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& s : pr.snapshots) {
  const std::string g = fmt::format("snapshots/stage_{:03d}", s.stage + 1);
  const size_t n = s.x.size();
  x += fmt::format(
      "   <Grid Name=\"stage {0}\" GridType=\"Uniform\">\n    <Time Value=\"{0}\"/>\n"
      "    <Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"{1}\">\n"
      "     <DataItem Format=\"HDF\" NumberType=\"Int\" Dimensions=\"{1} 2\">results.h5:/{2}/"
      "segments</DataItem>\n    </Topology>\n    <Geometry GeometryType=\"XY\">\n"
      "     <DataItem Format=\"HDF\" NumberType=\"Float\" Precision=\"8\" Dimensions=\"{3} 2\">"
      "results.h5:/{2}/endpoints_m</DataItem>\n    </Geometry>\n"
      "    <Attribute Name=\"angle_rad\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
      "     <DataItem Format=\"HDF\" NumberType=\"Float\" Precision=\"8\" Dimensions=\"{1}\">"
      "results.h5:/{2}/angle_rad</DataItem>\n    </Attribute>\n   </Grid>\n",
      s.stage + 1, n, g, 2 * n);
  }
  x += "  </Grid>\n </Domain>\n</Xdmf>\n";
  return x;
}

}  // namespace

void write_results_h5(const std::string& dir, const CaseSpec& spec, const Model& m,
                    const Progress& pr) {
  const std::string path = dir + "/results.h5", tmp = path + ".tmp";
  {
  const h5::Id f = h5::create_file(tmp);
  write_configuration(f, spec, m);
  write_stage_table(f, pr);
  write_theory(f, m);
  write_snapshots(f, spec, pr);
  h5::close_file(f);
  }
  fs::rename(tmp, path);
  write_text(dir + "/results.xdmf", xdmf_text(pr));
}


}  // namespace claydem::cases
