#include "case/runner.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <cstring>
#include <sstream>
#include <system_error>
#include <thread>

#include "case/model.hpp"
#include "case/plot_case_py.hpp"
#include "case/result_folder.hpp"
#include "io/atomic_file.hpp"
#include "io/binary.hpp"
#include "io/hash.hpp"
#include "io/hdf5.hpp"
#include "io/python.hpp"
#include "core/error.hpp"

namespace claydem::cases {
namespace fs = std::filesystem;

namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};  // the signal that asked to stop: SIGINT (Ctrl-C) or SIGTERM
extern "C" void on_interrupt(int sig) {
  g_signal = sig;
  g_stop = true;
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C kills at once
  std::signal(SIGTERM, SIG_DFL);
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The configuration at the end of a stage, kept for results.h5 and the pictures.
struct Snapshot {
  int stage = 0;
  long step = 0;
  double time_s = 0, width_m = 0, height_m = 0, sigma_xx_pa = 0, sigma_yy_pa = 0;
  std::vector<double> x, y, angle, length;
  std::vector<int> contacts;  // pairs i, j
};

Snapshot take_snapshot(const dem::World& w, int stage) {
  Snapshot s;
  s.stage = stage;
  s.step = w.step_count();
  s.time_s = w.time_s();
  s.width_m = w.cell().width_m;
  s.height_m = w.cell().height_m;
  s.sigma_xx_pa = w.stress().xx;
  s.sigma_yy_pa = w.stress().yy;
  const auto& p = w.platelets();
  for (size_t i = 0; i < p.size(); ++i) {
    s.x.push_back(p.position_m[i].x());
    s.y.push_back(p.position_m[i].y());
    s.angle.push_back(p.angle_rad[i]);
    s.length.push_back(p.length_m[i]);
  }
  for (const auto& pair : w.neighbors().pairs) {
    if (pair.history.active[0] || pair.history.active[1]) {
      s.contacts.push_back(static_cast<int>(pair.i));
      s.contacts.push_back(static_cast<int>(pair.j));
    }
  }
  return s;
}

// ---- progress: the stage records and snapshots a restart needs, beside world.ckpt ----------
struct StageResult {
  dem::StageRecord record;
  double wall_s = 0.0;
};

struct Progress {
  std::uint64_t case_hash = 0;
  int next_stage = 0;
  double wall_s = 0.0;
  // Where next_stage stands when the checkpoint was taken inside it (0 steps: not begun), so
  // that a restart goes on with the same steps (version 3; before, it started the stage over).
  dem::StageResume resume;
  double stage_wall_s = 0.0;
  std::vector<StageResult> stages;
  std::vector<Snapshot> snapshots;
  // Version 5: the threads the run used (a restart on others is not bit-identical), and the
  // world.ckpt this progress goes with: its size and FNV-1a hash, checked by a restart.
  int threads = 0;
  std::uint64_t world_size = 0, world_hash = 0;
};

// Version 5 ends with the FNV-1a hash of everything before it (a damaged file is refused).
constexpr char kProgressMagic[16] = "claydem-prog-v5";
constexpr char kProgressMagicV4[16] = "claydem-prog-v4";
// Versions 1 (before the quadrature-error estimate), 2 (before the cutoff's cost and the
// mid-stage resume) and 3 (before the balance criterion) are still read: their stages have
// none (the cutoff's cost is NaN: not measured), and an interrupted stage starts over
// (version 3: goes on with a fresh drift window).
constexpr char kProgressMagicV3[16] = "claydem-prog-v3";
constexpr char kProgressMagicV1[16] = "claydem-prog-v1";
constexpr char kProgressMagicV2[16] = "claydem-prog-v2";

// The one list of what the progress file holds, for writing and reading alike.
template <class Archive>
void serialize(Archive& ar, Progress& pr, int version = 5) {
  ar.value(pr.case_hash);
  ar.value(pr.next_stage);
  ar.value(pr.wall_s);
  if (version >= 5) {
    ar.value(pr.threads);
    ar.value(pr.world_size);
    ar.value(pr.world_hash);
  }
  if (version >= 3) {
    ar.value(pr.resume.steps);
    ar.value(pr.resume.double_layer_evaluations);
    ar.value(pr.stage_wall_s);
  }
  if (version >= 4) {
    ar.value(pr.resume.window_start_step);
    ar.value(pr.resume.window_start_void_ratio);
    ar.value(pr.resume.void_ratio_drift);
  } else {
    pr.resume.window_start_step = pr.resume.steps;
    pr.resume.void_ratio_drift = std::numeric_limits<double>::quiet_NaN();
  }
  ar.sequence(pr.stages, [&](StageResult& s) {
    auto& r = s.record;
    ar.value(r.stage);
    for (double* v :
         {&r.target_pa, &r.sigma_v_pa, &r.sigma_h_pa, &r.void_ratio, &r.coordination,
          &r.order_parameter, &r.principal_angle_rad, &r.contact_share, &r.cutoff_half_gap_m,
          &r.cutoff_pressure_pa, &r.unbalanced_force_ratio, &r.kinetic_energy_ratio, &s.wall_s})
      ar.value(*v);
    if (version >= 2) {
      for (double* v :
           {&r.quadrature_stress_error, &r.quadrature_force_error, &r.quadrature_torque_error})
        ar.value(*v);
      ar.value(r.quadrature_reference_panels);
    }
    if (version >= 3) {
      ar.value(r.cutoff_stress_error);
      ar.value(r.cutoff_reference_pressure_pa);
    } else {
      r.cutoff_stress_error = r.cutoff_reference_pressure_pa =
          std::numeric_limits<double>::quiet_NaN();
    }
    int converged = r.converged;  // stored as an int
    ar.value(converged);
    r.converged = converged != 0;
    ar.value(r.steps);
    ar.array(r.face_gaps_m);
    if (version >= 4) {
      for (double* v : {&r.unbalanced_torque_ratio, &r.max_force_ratio, &r.void_ratio_drift})
        ar.value(*v);
    } else {
      r.unbalanced_torque_ratio = r.max_force_ratio = r.void_ratio_drift =
          std::numeric_limits<double>::quiet_NaN();
    }
  });
  ar.sequence(pr.snapshots, [&](Snapshot& s) {
    ar.value(s.stage);
    ar.value(s.step);
    for (double* v : {&s.time_s, &s.width_m, &s.height_m, &s.sigma_xx_pa, &s.sigma_yy_pa})
      ar.value(*v);
    ar.array(s.x);
    ar.array(s.y);
    ar.array(s.angle);
    ar.array(s.length);
    ar.array(s.contacts);
  });
}

void save_progress(const Progress& pr, const std::string& path) {
  std::ostringstream o(std::ios::binary);
  o.write(kProgressMagic, sizeof kProgressMagic);
  io::BinaryWriter writer{o};
  serialize(writer, const_cast<Progress&>(pr));  // a writer only reads
  std::string bytes = std::move(o).str();
  const std::uint64_t hash = io::fnv1a_64(bytes);
  bytes.append(reinterpret_cast<const char*>(&hash), sizeof hash);
  io::write_file_atomic(path, bytes);
}

Progress load_progress(const std::string& path) {
  const std::string bytes = io::read_file(path, std::size_t(1) << 31);
  const int version = io::magic_version(bytes, {{kProgressMagic, 5},
                                                {kProgressMagicV4, 4},
                                                {kProgressMagicV3, 3},
                                                {kProgressMagicV2, 2},
                                                {kProgressMagicV1, 1}});
  auto damaged = [&](const std::string& why) {
    return InputError(fmt::format("{}: damaged progress file ({}); start over with --fresh", path,
                                  why));
  };
  if (version == 0) throw damaged("not a claydem progress file");
  std::string body = bytes;
  if (version >= 5) {
    std::uint64_t stored = 0;
    if (bytes.size() < 16 + sizeof stored) throw damaged("truncated");
    std::memcpy(&stored, bytes.data() + bytes.size() - sizeof stored, sizeof stored);
    body.resize(bytes.size() - sizeof stored);
    if (io::fnv1a_64(body) != stored) throw damaged("its checksum does not match its contents");
  }
  std::istringstream in(body, std::ios::binary);
  in.seekg(16);
  Progress pr;
  try {
    io::BinaryReader reader{in};
    serialize(reader, pr, version);
  } catch (const InputError& e) {
    throw damaged(e.what());
  }
  if (!in) throw damaged("truncated");
  if (pr.next_stage < 0 || pr.next_stage > static_cast<int>(pr.stages.size()) + 1 ||
      pr.resume.steps < 0) {
    throw damaged("bad stage index");
  }
  return pr;
}

// What identifies the case a checkpoint was written for: its case.toml text and variant.
std::string case_identity(const CaseSpec& s) {
  return s.source_text + "\n#variant " + s.variant;
}

// Its hash, by FNV-1a (stable across builds and libraries).
std::uint64_t case_hash(const CaseSpec& s) {
  return io::fnv1a_64(case_identity(s));
}

// Whether a progress file's hash is of this case: by case_hash, or by the std::hash that
// progress files written before 2026-12-18 hold (so their runs still restart).
bool same_case(std::uint64_t stored, const CaseSpec& s) {
  const std::string identity = case_identity(s);
  return stored == io::fnv1a_64(identity) || stored == std::hash<std::string>{}(identity);
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t k = static_cast<size_t>(pos);
  const double f = pos - k;
  return k + 1 < v.size() ? v[k] * (1 - f) + v[k + 1] * f : v[k];
}

std::string num(double v) {
  return std::isfinite(v) ? fmt::format("{:.6g}", v) : "nan";
}

std::string csv_field(const std::string& v) {  // RFC 4180 quoting where needed
  if (v.find_first_of(",\"\n") == std::string::npos) return v;
  std::string q = "\"";
  for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// ---- the files of a result folder ---------------------------------------------------------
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
                     num(r.target_pa / 1e3), num(r.sigma_h_pa / r.sigma_v_pa));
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
        num(r.sigma_h_pa / r.sigma_v_pa), num(r.void_ratio), num(m.theory[r.stage].void_ratio),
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

void write_results_h5(const std::string& dir, const CaseSpec& spec, const Model& m,
                      const Progress& pr) {
  const std::string path = dir + "/results.h5", tmp = path + ".tmp";
  {
    namespace h5 = io::h5;
    const h5::Id f = h5::create_file(tmp);
    const h5::Id cfg = h5::create_group(f, "configuration");
    h5::attribute(cfg, "case_toml", spec.source_text);
    h5::attribute(cfg, "variant", spec.variant);
    h5::attribute(cfg, "fluid", spec.fluid.electrolyte);
    h5::attribute(cfg, "double_layer_law", m.law_description);
    h5::attribute(cfg, "thickness_m", spec.clay.thickness_m);
    h5::attribute(cfg, "debye_length_m", m.fluid.debye_length_m());
    h5::close_group(cfg);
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
    // The pressure law the DEM used, sampled where it matters.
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
    h5::close_file(f);
  }
  fs::rename(tmp, path);
  // XDMF for ParaView: one grid per stage snapshot, the platelets as line segments.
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
  write_text(dir + "/results.xdmf", x);
}

// Cc over 100-1000 kPa, DEM (target, measured sigma, e of the stages run) and theory (every
// stage); where the run has fewer than two stages there, also over its own loading branch.
struct CompressionIndices {
  double dem = NAN, theory = NAN;
  double lo_pa = 0.0, hi_pa = 0.0, own_dem = NAN, own_theory = NAN;
  bool own_range() const { return !std::isfinite(dem) && std::isfinite(own_dem); }
};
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

std::string report_text(const std::string& dir, const CaseSpec& spec, const Model& m,
                        const Progress& pr,
                        const dem::World* w, bool complete, const std::vector<int>& pictures) {
  int converged = 0;
  for (const auto& s : pr.stages) converged += s.record.converged;
  std::string r =
      fmt::format("# {}{}\n\n", spec.title, spec.variant.empty() ? "" : " (" + spec.variant + ")");
  r += complete ? "" : "**Unfinished run**: the stages below are those completed so far.\n\n";
  r += fmt::format(
      "| | |\n|---|---|\n| fluid | {} mol/L, eps_r {:g}, {:g} K |\n| Debye length | {:.4g} nm |\n"
      "| surface | {} |\n| double-layer law | {} |\n| platelets | {} ({}), t = {:.4g} nm |\n"
      "| stages | {} of {} run, {} converged |\n| wall time | {:.1f} s |\n\n",
      spec.fluid.electrolyte.find(':') == std::string::npos
          ? fmt::format("{} {:g}", spec.fluid.electrolyte, spec.fluid.concentration_mol_per_l)
          : spec.fluid.electrolyte,
      spec.fluid.eps_r, spec.fluid.temperature_k, m.fluid.debye_length_m() * 1e9,
      m.surface.describe(), m.law_description, w ? w->platelets().size() : 0,
      spec.sample.generation, spec.clay.thickness_m * 1e9, pr.stages.size(), spec.stages_pa.size(),
      converged, pr.wall_s);
  if (fs::exists(dir + "/e_logp.png")) r += "![e-log p](e_logp.png)\n\n";
  r += "| stage | sigma_v kPa | e (DEM) | e (theory) | K0 | Z | S | contact share | converged "
       "| steps |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : pr.stages) {
    const auto& q = s.record;
    r += fmt::format(
        "| {} | {:.4g} | {:.4g} | {:.4g} | {:.3f} | {:.2f} | {:.3f} | {:.3f} | {} | {} |\n",
        q.stage + 1, q.sigma_v_pa / 1e3, q.void_ratio, m.theory[q.stage].void_ratio,
        q.sigma_h_pa / q.sigma_v_pa, q.coordination, q.order_parameter, q.contact_share,
        q.converged ? "yes" : "**no**", q.steps);
  }
  const CompressionIndices cc = compression_indices(pr, m);
  r += fmt::format(
      "\nCompression index Cc over 100-1000 kPa: DEM {}, parallel-plate theory {}",
      std::isfinite(cc.dem) ? fmt::format("{:.3f}", cc.dem) : "n/a (fewer than two stages there)",
      std::isfinite(cc.theory) ? fmt::format("{:.3f}", cc.theory) : "n/a");
  if (cc.own_range()) {
    r += fmt::format("; over this run's loading stages, {:g}-{:g} kPa: DEM {:.3f}, theory {:.3f}",
                     cc.lo_pa / 1e3, cc.hi_pa / 1e3, cc.own_dem, cc.own_theory);
  }
  r += ".\n\n";
  if (!pr.stages.empty() && spec.double_layer.law != "none") {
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
        spec.double_layer.quadrature == "pieces"
            ? std::string("exact pieces")
            : fmt::format("{} panels per face", spec.double_layer.panels),
        pr.stages.front().record.quadrature_reference_panels, stress, force,
        stress > 0.01
            ? " **More than 1 % of the stress: use `double_layer.quadrature = \"pieces\"` "
              "or more `double_layer.panels`.**"
            : "");
  }
  for (int k : pictures) r += fmt::format("![stage {0}](config_stage_{0:03d}.png)\n", k);
  r += "\nFiles: `e_logp.csv`, `stages.csv` (every recorded quantity per stage), `theory.csv`, "
       "`results.h5` (configuration, stage table, face-gap distributions, snapshots, PB table), "
       "`results.xdmf` (open in ParaView), `run.log`.\n";
  return r;
}

// ---- one variant ---------------------------------------------------------------------------
class Log {
 public:
  Log(std::string path, bool quiet, std::string prefix, std::mutex& m)
      : file_(path, std::ios::app), quiet_(quiet), prefix_(std::move(prefix)), mutex_(m) {}
  void line(const std::string& s) {
    std::lock_guard lock(mutex_);
    file_ << s << '\n';
    file_.flush();
    if (!quiet_) fmt::print("{}{}\n", prefix_, s);
    std::fflush(stdout);
  }

 private:
  std::ofstream file_;
  bool quiet_;
  std::string prefix_;
  std::mutex& mutex_;
};

enum class Outcome { done, interrupted, diverged, bad_input };

// Whether a finished run's report is missing or older than its progress file (a run killed
// between its last checkpoint and its report).
bool outputs_behind(const std::string& dir) {
  std::error_code ec;
  const auto progress = fs::last_write_time(dir + "/checkpoint/progress.bin", ec);
  if (ec) return false;
  const auto report = fs::last_write_time(dir + "/report.md", ec);
  return ec || report < progress;
}

// ---- the checkpoint pair: world.ckpt and progress.bin, bound by the world's hash ------------
// Written in an order that a kill at any point leaves one good pair: the old world is kept as
// world.prev.ckpt until the new progress (which names the new world's size and hash) is in
// place; then it goes. A restart takes whichever world the progress names (bound_world_bytes).
void save_checkpoint_pair(const std::string& dir, const std::string& world, Progress& pr) {
  const std::string ckpt = dir + "/checkpoint/world.ckpt";
  const std::string prev = dir + "/checkpoint/world.prev.ckpt";
  pr.world_size = world.size();
  pr.world_hash = io::fnv1a_64(world);
  std::error_code ec;
  io::fault_point();
  if (fs::exists(ckpt, ec)) fs::rename(ckpt, prev, ec);  // the old pair's world stays
  io::write_file_atomic(ckpt, world);
  save_progress(pr, dir + "/checkpoint/progress.bin");
  io::fault_point();
  fs::remove(prev, ec);
}

// The world.ckpt bytes that the progress (its size and hash; 0 for progress files before
// version 5, which name none) goes with: world.ckpt, or world.prev.ckpt if a kill came between
// the renames of save_checkpoint_pair (it is then put back as world.ckpt). Neither: a damaged
// checkpoint, an InputError that says so and advises --fresh. Only with repair (a restart, which
// holds the folder's lock) are the files put right and a killed writer's temporaries removed.
std::string bound_world_bytes(const std::string& dir, std::uint64_t size, std::uint64_t hash,
                              bool repair) {
  const std::string ckpt = dir + "/checkpoint/world.ckpt";
  const std::string prev = dir + "/checkpoint/world.prev.ckpt";
  std::error_code ec;
  // What a killed writer left: temporaries of either file.
  for (const auto& e : fs::directory_iterator(dir + "/checkpoint", ec)) {
    if (!repair) break;
    const std::string name = e.path().filename().string();
    if (name.rfind("world.ckpt.tmp", 0) == 0 || name.rfind("progress.bin.tmp", 0) == 0) {
      fs::remove(e.path(), ec);
    }
  }
  auto matches = [&](const std::string& bytes) {
    return size == 0 || (bytes.size() == size && io::fnv1a_64(bytes) == hash);
  };
  if (fs::exists(ckpt, ec)) {
    std::string bytes = io::read_file(ckpt);
    if (matches(bytes)) {
      if (repair) fs::remove(prev, ec);
      return bytes;
    }
  }
  if (fs::exists(prev, ec)) {
    std::string bytes = io::read_file(prev);
    if (matches(bytes)) {
      if (repair) fs::rename(prev, ckpt, ec);
      if (ec) throw InputError(fmt::format("{}: cannot put it back as {} ({})", prev, ckpt,
                                           ec.message()));
      return bytes;
    }
  }
  throw InputError(fmt::format(
      "{}: damaged checkpoint (it is not the world that {}/checkpoint/progress.bin was written "
      "with: its size or checksum differs); start over with --fresh",
      ckpt, dir));
}

struct VariantRun {
  const CaseSpec& spec;
  const Model& model;  // built once by run_case
  std::string dir;
  int threads;
  bool restart;
  bool quiet;
  std::mutex& print_mutex;
};

Outcome run_variant(const VariantRun& v) {
  const CaseSpec& spec = v.spec;
  fs::create_directories(v.dir + "/checkpoint");
  Log log(v.dir + "/run.log", v.quiet, spec.variant.empty() ? "" : "[" + spec.variant + "] ",
          v.print_mutex);
  const std::string ckpt = v.dir + "/checkpoint/world.ckpt";
  const std::string prog = v.dir + "/checkpoint/progress.bin";
  const auto t_start = Clock::now();
  const Model& m = v.model;
  auto w = build_world(spec, m, v.threads);
  Progress pr;
  pr.case_hash = case_hash(spec);
  if (v.restart) {
    pr = load_progress(prog);  // of this very case (run_case checked)
    w->load_checkpoint_bytes(bound_world_bytes(v.dir, pr.world_size, pr.world_hash, true), ckpt);
    log.line(pr.next_stage >= static_cast<int>(spec.stages_pa.size())
                 ? std::string("restarted after the last stage: writing its results")
             : pr.resume.steps > 0
                 ? fmt::format("restarting in stage {} of {}, at step {}", pr.next_stage + 1,
                               spec.stages_pa.size(), pr.resume.steps)
                 : fmt::format("restarting at stage {} of {}", pr.next_stage + 1,
                               spec.stages_pa.size()));
  } else {
    log.line(fmt::format("{}: {} platelets, {} stages, {} thread(s); law: {}", spec.title,
                         w->platelets().size(), spec.stages_pa.size(), v.threads,
                         m.law_description));
  }
  write_text(v.dir + "/theory.csv",
             theory_text(m, spec.double_layer.law != "pb" && spec.double_layer.law != "pb-direct" &&
                                spec.double_layer.law != "none"));
  const dem::StageControl control = stage_control(spec);
  const double wall_before = pr.wall_s;
  long checkpoint_step = -1;  // the world's step at the last checkpoint written
  auto checkpoint = [&] {
    pr.wall_s = wall_before + seconds_since(t_start);
    pr.threads = v.threads;
    save_checkpoint_pair(v.dir, w->checkpoint_bytes(), pr);
    checkpoint_step = w->step_count();
  };
  auto write_tables = [&] {
    write_text(v.dir + "/e_logp.csv", e_logp_text(pr));
    write_text(v.dir + "/stages.csv", stages_text(pr, m));
    write_results_h5(v.dir, spec, m, pr);
  };
  Outcome outcome = Outcome::done;
  const int n_stages = static_cast<int>(spec.stages_pa.size());
  // The generated sample is the first good state: a run that diverges in its first stage keeps
  // it, and --restart starts from it.
  if (!v.restart) checkpoint();
  // A restart after the last stage (killed before its tables and report were written).
  if (pr.next_stage >= n_stages) write_tables();
  try {
    for (int k = pr.next_stage; k < n_stages; ++k) {
      const double target = spec.stages_pa[k];
      const auto t_stage = Clock::now();
      // Resumed inside this stage (a restart), or from its start.
      const dem::StageResume resume = pr.next_stage == k ? pr.resume : dem::StageResume{};
      const double stage_wall_before = pr.next_stage == k ? pr.stage_wall_s : 0.0;
      auto t_print = Clock::now(), t_ckpt = Clock::now();
      long last_steps = resume.steps;
      auto t_rate = Clock::now();
      double rate = 0.0;
      auto monitor = [&](const dem::World& world, const dem::StageRecord& r) {
        if (g_stop) return true;
        if (seconds_since(t_print) > 2.0) {
          const double dt = seconds_since(t_rate);
          rate = (r.steps - last_steps) / std::max(dt, 1e-9);
          last_steps = r.steps;
          t_rate = Clock::now();
          const double eta = (control.max_steps - r.steps) / std::max(rate, 1e-9);
          log.line(fmt::format(
              "stage {}/{}  target {:.4g} kPa  sigma_v {:.4g} kPa  e {:.4g}  unbalanced {:.2g}  "
              "{:.0f} steps/s  step {} of at most {} (ETA <= {:.0f} s)",
              k + 1, n_stages, target / 1e3, world.stress().yy / 1e3, r.void_ratio,
              r.unbalanced_force_ratio, rate, r.steps, control.max_steps, eta));
          t_print = Clock::now();
        }
        if (seconds_since(t_ckpt) > spec.numerics.checkpoint_every_s) {
          pr.next_stage = k;  // a restart goes on in this stage from the saved state
          pr.resume = dem::resume_point(r);
          pr.stage_wall_s = stage_wall_before + seconds_since(t_stage);
          checkpoint();
          t_ckpt = Clock::now();
        }
        return false;
      };
      dem::StageRecord r = dem::run_stage(*w, k, target, control, monitor, resume);
      if (r.interrupted) {
        pr.next_stage = k;
        pr.resume = dem::resume_point(r);
        pr.stage_wall_s = stage_wall_before + seconds_since(t_stage);
        checkpoint();
        write_tables();
        log.line(
            fmt::format("interrupted in stage {}: checkpoint written to {}; continue with "
                        "claydem run {} --restart",
                        k + 1, v.dir + "/checkpoint", spec.directory));
        return Outcome::interrupted;
      }
      StageResult sr{r, stage_wall_before + seconds_since(t_stage)};
      pr.stages.push_back(sr);
      pr.resume = {};
      pr.stage_wall_s = 0.0;
      if (spec.output.snapshots == "all" || spec.output.pictures != "none" ||
          !spec.output.picture_stages.empty()) {
        pr.snapshots.push_back(take_snapshot(*w, k));
      }
      pr.next_stage = k + 1;
      checkpoint();
      write_tables();
      log.line(fmt::format(
          "stage {}/{} {}: sigma_v {:.4g} kPa, e {:.4g} (theory {:.4g}), K0 {:.3f}, Z {:.2f}, "
          "contact share {:.3f}, {} steps, {:.1f} s{}{}",
          k + 1, n_stages, r.converged ? "converged" : "NOT converged (budget spent)",
          r.sigma_v_pa / 1e3, r.void_ratio, m.theory[k].void_ratio, r.sigma_h_pa / r.sigma_v_pa,
          r.coordination, r.contact_share, r.steps, sr.wall_s,
          spec.numerics.double_layer_max_interval > 1 && r.double_layer_evaluations > 0
              ? fmt::format("; double layer held {:.3g} steps on average",
                            static_cast<double>(r.steps) *
                                static_cast<double>(w->platelets().size()) /
                                static_cast<double>(r.double_layer_evaluations))
              : "",
          r.quadrature_reference_panels > 0
              ? fmt::format("; double-layer quadrature error {:.2g} of sigma_v, forces {:.2g}",
                            r.quadrature_stress_error, r.quadrature_force_error)
              : ""));
    }
  } catch (const InputError& e) {
    // Found only mid-run (a cell too small for the next stage's reach, say): the completed
    // stages are kept, and so is the last checkpoint.
    write_tables();
    log.line(fmt::format("stopped: {}; the completed stages are in {}", e.what(), v.dir));
    throw;
  } catch (const dem::DivergenceError& e) {
    write_tables();
    // The case keys that act on it: contact stiffness (overlap) or the time step (non-finite).
    const bool overlap = e.cause == dem::DivergenceError::Cause::runaway_overlap;
    log.line(
        fmt::format("the run diverged and was stopped: {} ({}), then run it again with "
                    "--fresh; the last good checkpoint (step {}, stage {}) is kept in {} "
                    "(--restart goes on only with the case unchanged, and would diverge again)",
                    e.what(),
                    overlap ? "in the case file: raise contact.stiffness_to_stress (or "
                              "contact.normal_stiffness_pa), or lower "
                              "numerics.time_step_factor"
                    : e.cause == dem::DivergenceError::Cause::cell_runaway
                        ? "in the case file: lower numerics.mass_scale or "
                          "numerics.inertial_number (the servo's rate)"
                        : "in the case file: lower numerics.time_step_factor or raise "
                          "numerics.damping_coefficient",
                    checkpoint_step, pr.next_stage + 1, v.dir + "/checkpoint"));
    outcome = Outcome::diverged;
  }
  pr.wall_s = wall_before + seconds_since(t_start);
  // Pictures: first and last stage, every stage, or none.
  std::vector<int> pictures;
  if (spec.output.plots &&
      (spec.output.pictures != "none" || !spec.output.picture_stages.empty())) {
    for (const auto& s : pr.snapshots) {
      const bool end = &s == &pr.snapshots.front() || &s == &pr.snapshots.back();
      const auto& chosen = spec.output.picture_stages;
      const bool pick = chosen.empty()
                            ? spec.output.pictures == "all" || end
                            : std::find(chosen.begin(), chosen.end(), s.stage + 1) != chosen.end();
      if (pick) pictures.push_back(s.stage + 1);
    }
  }
  // The figures of this run only: earlier ones go first, and the report links only those that
  // were drawn (a failed plot leaves no link to a file that is not there).
  std::error_code ec;
  fs::remove(v.dir + "/e_logp.png", ec);
  for (const auto& e : fs::directory_iterator(v.dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("config_stage_", 0) == 0 && e.path().extension() == ".png") {
      fs::remove(e.path(), ec);
    }
  }
  if (spec.output.plots) {
    std::string list;
    for (int k : pictures) list += (list.empty() ? "" : ",") + std::to_string(k);
    if (!io::run_python_plot(kPlotCaseScript,
                             {"variant", v.dir, spec.title, spec.output.experimental_csv, list},
                             "matplotlib, h5py")) {
      log.line("the plots failed (see the message above); report.md links none of them");
    }
  }
  std::erase_if(pictures, [&](int k) {
    return !fs::exists(fmt::format("{}/config_stage_{:03d}.png", v.dir, k));
  });
  write_text(v.dir + "/report.md",
             report_text(v.dir, spec, m, pr, w.get(), outcome == Outcome::done, pictures));
  if (outcome == Outcome::done) {
    log.line(fmt::format("done in {:.1f} s: {}/report.md", pr.wall_s, v.dir));
  }
  return outcome;
}

std::string variant_dir(const std::string& out, const CaseSpec& s) {
  if (s.variant.empty()) return out;
  // key=value pairs joined by "__", with characters awkward in a path made '_'.
  std::string name;
  for (const auto& [key, value] : s.swept) {
    std::string part = key.substr(key.rfind('.') + 1) + "=" + value;
    for (char& c : part) {
      if (c == '/' || c == ' ' || c == ':' || c == '+' || c == ',' || c == '\'' || c == '"')
        c = '_';
    }
    name += (name.empty() ? "" : "__") + part;
  }
  return out + "/" + name;
}

// The progress of the run (finished or not) in dir, if it is one of this variant of this very
// case.
std::optional<Progress> run_of_this_case(const CaseSpec& v, const std::string& dir) {
  const std::string prog = dir + "/checkpoint/progress.bin";
  if (!fs::exists(prog)) return std::nullopt;
  Progress pr = load_progress(prog);
  if (!same_case(pr.case_hash, v)) return std::nullopt;
  return pr;
}

// Every variant its own result folder: values that differ only in characters a folder name
// does not keep would otherwise share one.
void check_distinct_folders(const std::vector<CaseSpec>& variants) {
  for (size_t k = 0; k < variants.size(); ++k) {
    for (size_t j = 0; j < k; ++j) {
      if (variant_dir("", variants[j]) == variant_dir("", variants[k])) {
        throw InputError(fmt::format(
            "{}: the variants {} and {} would share the result folder {}; make their values "
            "differ in more than the characters / : + , ' \" and space",
            variants[k].file, variants[j].variant, variants[k].variant,
            fs::path(variant_dir("", variants[k])).filename().string()));
      }
    }
  }
}

// A variant's label (key=value parts joined by "," as in CaseSpec::variant, or by "__" as in
// its folder name) with every number in its shortest exact form, as the reader names them: so
// --variant concentration_mol_per_l=1e-2 finds the variant named ...=0.01.
std::string normalized_label(const std::string& label) {
  std::string out, part;
  auto flush = [&] {
    const size_t eq = part.find('=');
    if (eq != std::string::npos && eq + 1 < part.size()) {
      const char* value = part.c_str() + eq + 1;
      char* stop = nullptr;
      const double d = std::strtod(value, &stop);
      if (*stop == '\0' && std::isfinite(d)) part = part.substr(0, eq + 1) + fmt::format("{}", d);
    }
    out += part;
    part.clear();
  };
  for (size_t k = 0; k < label.size(); ++k) {
    const bool folder_join = label.compare(k, 2, "__") == 0;
    if (label[k] == ',' || folder_join) {
      flush();
      out += ',';
      if (folder_join) ++k;
    } else {
      part += label[k];
    }
  }
  flush();
  return out;
}

}  // namespace

int run_case(const std::vector<CaseSpec>& variants, const RunOptions& o) {
  const CaseSpec& first = variants.front();
  const std::string out = o.out_dir.empty() ? first.directory + "/results" : o.out_dir;
  // Build every model before writing anything: a bad case leaves no folder behind.
  std::vector<Model> models;
  for (const auto& v : variants) models.push_back(build_model(v));
  // --variant: which of them run (a name is a variant folder's or a variant's label).
  std::vector<char> selected(variants.size(), o.variants.empty());
  for (const auto& name : o.variants) {
    std::string names;
    bool found = false;
    for (size_t k = 0; k < variants.size(); ++k) {
      const std::string folder = fs::path(variant_dir(out, variants[k])).filename().string();
      if (!variants[k].variant.empty() &&
          (name == folder || name == variants[k].variant ||
           normalized_label(name) == normalized_label(variants[k].variant))) {
        selected[k] = found = true;
      }
      names += (k ? ", " : "") + folder;
    }
    if (!found) {
      throw InputError(variants.size() > 1
                           ? fmt::format("--variant {}: {} has no such variant; its variants are {}",
                                         name, first.file, names)
                           : fmt::format("--variant {}: {} is not a sweep (it has one variant)",
                                         name, first.file));
    }
  }
  check_distinct_folders(variants);
  // Make every chosen variant's sample too, before writing anything: a case whose cell or
  // placement cannot be made (too few platelets for the double layer's reach, say) is bad
  // input, found by `validate` and here alike.
  for (size_t k = 0; k < variants.size(); ++k) {
    if (selected[k]) build_world(variants[k], models[k], 1);
  }
  // The folder must be this case's, or new (result_folder.hpp): another case's results, or
  // files claydem did not record writing, are never replaced.
  const bool default_folder = o.out_dir.empty() || fs::weakly_canonical(fs::absolute(out)) ==
                                                       fs::weakly_canonical(fs::absolute(
                                                           first.directory + "/results"));
  check_result_folder(out, first.file, default_folder);
  // With --restart, the variants of an interrupted sweep that had not begun (no checkpoint)
  // start now; there must be a checkpoint to restart from in at least one of them.
  std::vector<char> begun(variants.size(), 0);
  std::string first_missing;
  for (size_t k = 0; k < variants.size(); ++k) {
    if (!selected[k]) continue;
    const CaseSpec& v = variants[k];
    const std::string dir = variant_dir(out, v);
    const std::string prog = dir + "/checkpoint/progress.bin";
    const bool has = fs::exists(prog);
    begun[k] = has;
    if (!has && first_missing.empty()) first_missing = dir + "/checkpoint";
    // A restart goes on with the case the checkpoint was written for, finished or not.
    if (o.restart && has && !same_case(load_progress(prog).case_hash, v)) {
      throw InputError(
          fmt::format("{}: the case changed since the checkpoint in {}; run "
                      "without --restart (and with --fresh) to start over",
                      v.file, dir));
    }
    if (!o.restart && !o.fresh && has &&
        load_progress(prog).next_stage < static_cast<int>(v.stages_pa.size())) {
      throw InputError(fmt::format(
          "{} holds an unfinished run; continue it with --restart, or start over with --fresh",
          dir));
    }
  }
  if (o.restart && std::none_of(begun.begin(), begun.end(), [](char b) { return b != 0; })) {
    throw InputError(fmt::format("--restart: no checkpoint in {}", first_missing));
  }
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const int threads = o.threads > 0                ? o.threads
                      : first.numerics.threads > 0 ? first.numerics.threads
                                                   : cores;
  g_stop = false;
  g_signal = 0;
  // Ctrl-C and SIGTERM (a batch scheduler's time limit) both checkpoint and stop.
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  if (std::error_code ec; !fs::create_directories(out, ec) && ec) {
    throw InputError(fmt::format("{}: cannot create the result folder ({}); {}", out, ec.message(),
                                 o.out_dir.empty() ? "give a writable one with --out"
                                                   : "--out must name a writable folder"));
  }
  const ResultFolderLock lock(out);  // one claydem at a time in a result folder
  ResultManifest manifest{fs::weakly_canonical(fs::absolute(first.file)).string(),
                          owned_folders(out, default_folder)};
  if (!o.restart && o.variants.empty()) {
    // A new run replaces the variant folders an earlier run of this case made (its manifest
    // lists them), so no stale variant of an earlier sweep is left beside the new ones.
    for (const auto& name : manifest.folders) fs::remove_all(out + "/" + name);
    manifest.folders.clear();
    fs::remove_all(out + "/checkpoint");
    fs::remove(out + "/run.log");
  } else if (!o.restart) {  // only the chosen variants start over; the others are kept
    for (size_t k = 0; k < variants.size(); ++k) {
      if (selected[k]) fs::remove_all(variant_dir(out, variants[k]));
    }
  }
  for (const auto& v : variants) {
    const std::string name = fs::path(variant_dir(out, v)).filename().string();
    if (!v.variant.empty() && std::find(manifest.folders.begin(), manifest.folders.end(),
                                        name) == manifest.folders.end()) {
      manifest.folders.push_back(name);
    }
  }
  write_manifest(out, manifest);
  std::mutex print_mutex;
  std::vector<Outcome> outcomes(variants.size(), Outcome::done);
  std::vector<std::string> errors(variants.size());
  // Independent variants in parallel: as many at once as there are threads, each on its share.
  const int chosen = static_cast<int>(std::count(selected.begin(), selected.end(), 1));
  const int workers = std::min<int>(threads, chosen);
  const int each = std::max(1, threads / workers);
  // A restart on other threads is not bit-identical to the run it continues: refused, unless
  // --threads asks for it, and then said.
  for (size_t k = 0; o.restart && k < variants.size(); ++k) {
    if (!selected[k] || !begun[k]) continue;
    const std::string dir = variant_dir(out, variants[k]);
    const Progress pr = load_progress(dir + "/checkpoint/progress.bin");
    if (pr.threads == 0 || pr.threads == each ||
        pr.next_stage >= static_cast<int>(variants[k].stages_pa.size())) {
      continue;
    }
    if (o.threads <= 0) {
      throw InputError(fmt::format(
          "{}: the checkpoint was written by a run on {} thread(s), and this restart would use "
          "{}; give --threads {} to go on to the same bits, or --threads {} to go on on {} "
          "(no longer bit-identical to an uninterrupted run)",
          dir, pr.threads, each, pr.threads * workers, threads, each));
    }
    fmt::print(stderr,
               "claydem: warning: {} was run on {} thread(s) and goes on on {}: the continuation "
               "is no longer bit-identical to an uninterrupted run\n",
               dir, pr.threads, each);
  }
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t k; (k = next++) < variants.size();) {
      if (!selected[k]) continue;
      if (g_stop) {
        outcomes[k] = Outcome::interrupted;
        continue;
      }
      const std::string dir = variant_dir(out, variants[k]);
      const bool resume = o.restart && begun[k] &&
                          load_progress(dir + "/checkpoint/progress.bin").next_stage <
                              static_cast<int>(variants[k].stages_pa.size());
      // Finished before: nothing to run, but a run killed after its last checkpoint may not
      // have written its tables and report yet (they are older than its progress): again.
      if (o.restart && begun[k] && !resume && !outputs_behind(dir)) continue;
      try {
        outcomes[k] = run_variant({variants[k], models[k], dir, each, o.restart && begun[k],
                                   o.quiet, print_mutex});
      } catch (const InputError& e) {
        errors[k] = e.what();
        outcomes[k] = Outcome::bad_input;
      } catch (const std::exception& e) {
        errors[k] = e.what();
        outcomes[k] = Outcome::diverged;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < workers; ++k) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  int status = 0;
  for (size_t k = 0; k < variants.size(); ++k) {
    if (!errors[k].empty()) {
      fmt::print(stderr, "claydem: {}{}{}\n", outcomes[k] == Outcome::bad_input ? "error: " : "",
                 variants[k].variant.empty() ? "" : "[" + variants[k].variant + "] ", errors[k]);
      status = std::max(status, 2);
    }
    if (outcomes[k] == Outcome::diverged) {
      status = std::max(status, 3);
      // Said on the terminal also with -q: run.log has the diagnostic and the advice.
      if (errors[k].empty()) {
        fmt::print(stderr, "claydem: {}the run diverged and was stopped; {}/run.log says why\n",
                   variants[k].variant.empty() ? "" : "[" + variants[k].variant + "] ",
                   variant_dir(out, variants[k]));
      }
    }
  }
  for (auto oc : outcomes) {
    if (oc == Outcome::interrupted) status = g_signal == SIGTERM ? 143 : 130;
  }
  if (variants.size() > 1) {
    // The sweep's combined table and plot, of every variant whose folder holds a run of this
    // case (all of them, but for those that --variant left out and that never ran).
    std::vector<std::string> names;  // each variant's folder name
    std::vector<std::optional<Progress>> runs;
    for (const auto& v : variants) {
      const std::string dir = variant_dir(out, v);
      names.push_back(fs::path(dir).filename().string());
      runs.push_back(run_of_this_case(v, dir));
    }
    std::string t = "variant";
    for (const auto& kv : first.swept) t += "," + kv.first;
    t += ",stage,sigma_v_kPa,void_ratio,converged,void_ratio_theory\n";
    for (size_t k = 0; k < variants.size(); ++k) {
      const CaseSpec& v = variants[k];
      const Model& m = models[k];
      if (!runs[k]) continue;
      for (const auto& s : runs[k]->stages) {
        t += csv_field(names[k]);
        for (const auto& kv : v.swept) {
          t += ',';
          t += csv_field(kv.second);
        }
        t += fmt::format(",{},{},{},{},{}\n", s.record.stage + 1, num(s.record.sigma_v_pa / 1e3),
                         num(s.record.void_ratio), s.record.converged ? "true" : "false",
                         num(m.theory[s.record.stage].void_ratio));
      }
    }
    write_text(out + "/sweep.csv", t);
    std::error_code ec;
    fs::remove(out + "/e_logp.png", ec);
    if (first.output.plots) {
      io::run_python_plot(kPlotCaseScript,
                          {"sweep", out, first.title, first.output.experimental_csv, ""},
                          "matplotlib, h5py");
    }
    std::string r = fmt::format("# {}: sweep of {} variants\n\n{}", first.title,
                                variants.size(),
                                fs::exists(out + "/e_logp.png") ? "![e-log p](e_logp.png)\n\n"
                                                                : "");
    r += "| variant | stages converged | Cc 100-1000 kPa (DEM) | Cc (theory) | report |\n"
         "|---|---|---|---|---|\n";
    for (size_t k = 0; k < variants.size(); ++k) {
      const CaseSpec& v = variants[k];
      const Model& m = models[k];
      if (!runs[k]) {
        r += fmt::format("| {} | not run | | | |\n", v.variant);
        continue;
      }
      int conv = 0;
      for (const auto& q : runs[k]->stages) conv += q.record.converged;
      const CompressionIndices cc = compression_indices(*runs[k], m);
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
    write_text(out + "/report.md", r);
  }
  if (status == 130 || status == 143) {
    fmt::print(stderr, "claydem: {}; continue with: claydem run {} --restart{}\n",
               status == 143 ? "stopped by SIGTERM" : "interrupted", first.directory,
               o.out_dir.empty() ? "" : " --out " + o.out_dir);
  }
  return status;
}

std::string theory_csv(const std::vector<CaseSpec>& variants) {
  std::string t;
  for (const auto& v : variants) {
    const Model m = build_model(v);
    std::string part = theory_text(m, false);
    if (variants.size() > 1) {
      // A variant column in front of every row.
      std::string out;
      size_t pos = 0;
      bool header = true;
      while (pos < part.size()) {
        const size_t end = part.find('\n', pos);
        const std::string line = part.substr(pos, end - pos);
        if (header) {
          if (t.empty()) out += "variant," + line + "\n";
        } else {
          out += csv_field(v.variant) + "," + line + "\n";
        }
        header = false;
        pos = end + 1;
      }
      part = out;
    } else if (!t.empty()) {
      part = part.substr(part.find('\n') + 1);
    }
    t += part;
  }
  return t;
}

namespace {
// From the map of the DEM pair force against the 2D PB (docs/validation.md, "The DEM pair
// force against the 2D PB solve", scripts/pair_map.py): the length, in Debye lengths, from which
// on the normal force of every stacked pair measured is within 5 % of the 2D PB's, in all three
// fluids (1 mM and 100 mM NaCl, 1 mM CaCl2) at half-gaps of 0.1-3 Debye lengths: at 20 and 30
// (worst 0.958), not at 10 (0.927).
constexpr double kFivePercentLengthDebye = 20.0;

// The warning for one variant, or "".
std::string short_platelet_warning(const CaseSpec& v, const Model& m, const dem::World& w) {
  if (v.double_layer.law == "none") return "";
  const auto& lengths = w.platelets().length_m;
  const double shortest = *std::min_element(lengths.begin(), lengths.end());
  const double debye = m.fluid.debye_length_m();
  if (shortest >= kFivePercentLengthDebye * debye) return "";
  return fmt::format(
      "{}{}: platelets as short as {:.3g} nm are {:.2g} Debye lengths ({:.3g} nm) long; below "
      "{:g} Debye lengths ({:.3g} nm here) the DEM's double-layer force between two platelets "
      "is more than 5 % off the 2D Poisson-Boltzmann force, and in tilted pairs its lateral "
      "force and torque can point the wrong way (docs/validation.md, \"The DEM pair force "
      "against the 2D PB solve\")",
      v.file, v.variant.empty() ? "" : " [" + v.variant + "]", shortest * 1e9, shortest / debye,
      debye * 1e9, kFivePercentLengthDebye, kFivePercentLengthDebye * debye * 1e9);
}
}  // namespace

std::string describe_case(const std::vector<CaseSpec>& variants,
                          std::vector<std::string>* warnings) {
  check_distinct_folders(variants);
  std::string out;
  for (const auto& v : variants) {
    const Model m = build_model(v);
    auto w = build_world(v, m, 1);
    if (warnings) {
      if (std::string text = short_platelet_warning(v, m, *w); !text.empty()) {
        warnings->push_back(std::move(text));
      }
    }
    out += fmt::format(
        "{}{}: {} platelets ({}), t = {:.4g} nm, cell {:.4g} x {:.4g} nm, {} stage{} "
        "from {:g} kPa (peak {:g}, last {:g}), law {}, Debye length {:.4g} nm\n",
        v.title, v.variant.empty() ? "" : " [" + v.variant + "]", w->platelets().size(),
        v.sample.generation, v.clay.thickness_m * 1e9, w->cell().width_m * 1e9,
        w->cell().height_m * 1e9, v.stages_pa.size(), v.stages_pa.size() == 1 ? "" : "s",
        v.stages_pa.front() / 1e3, *std::max_element(v.stages_pa.begin(), v.stages_pa.end()) / 1e3,
        v.stages_pa.back() / 1e3, m.law_description, m.fluid.debye_length_m() * 1e9);
  }
  return out;
}

std::string quadrature_report(const std::vector<CaseSpec>& variants, const std::string& out_dir,
                              const std::vector<int>& panels, int reference_panels, int threads) {
  const std::string out = out_dir.empty() ? variants.front().directory + "/results" : out_dir;
  std::string r;
  // Every variant that has a checkpoint (of a sweep, those that ran); none at all is an error.
  std::string missing;
  for (const auto& v : variants) {
    const std::string ckpt = variant_dir(out, v) + "/checkpoint/world.ckpt";
    if (!fs::exists(ckpt)) {
      if (missing.empty()) missing = ckpt;
      continue;
    }
    const Model m = build_model(v);
    auto w = build_world(v, m, threads);
    const Progress pr = load_progress(variant_dir(out, v) + "/checkpoint/progress.bin");
    w->load_checkpoint_bytes(
        bound_world_bytes(variant_dir(out, v), pr.world_size, pr.world_hash, false), ckpt);
    const dem::DoubleLayer* ddl = w->double_layer();
    if (!ddl) throw InputError(fmt::format("{}: the case has no double layer", v.file));
    // The world holds the first stage's cutoff; the checkpoint's stage had its own: the last
    // completed one, or the one it was taken in (an interrupted run).
    const bool inside = pr.resume.steps > 0;
    const int stage = std::clamp(inside ? pr.next_stage : pr.next_stage - 1, 0,
                                 static_cast<int>(v.stages_pa.size()) - 1);
    dem::DoubleLayer d = *ddl;
    d.cutoff_half_gap_m = cutoff_half_gap_m(v, m, v.stages_pa[stage]);
    const int ddl_panels = ddl->panels;
    const auto ddl_quadrature = ddl->quadrature;
    const double sigma = w->stress().yy;
    r += fmt::format(
        "## {}{}\n\nAt the last checkpoint ({}, {} platelets, sigma_yy {:.4g} kPa, cutoff "
        "half-gap {:.4g} nm), against {} panels per face:\n\n| panels | double-layer sigma_yy "
        "error / sigma_yy | force error, rms / (sigma_yy L) | torque error, rms / (sigma_yy L^2) "
        "|\n|---|---|---|---|\n",
        v.title, v.variant.empty() ? "" : " (" + v.variant + ")",
        inside ? fmt::format("stage {}, unfinished, at step {}", stage + 1, pr.resume.steps)
        : pr.next_stage == 0 ? std::string("the generated sample, before stage 1")
                             : fmt::format("end of stage {}", stage + 1),
        w->platelets().size(), sigma / 1e3, d.cutoff_half_gap_m * 1e9, reference_panels);
    for (int p : panels) {
      d.panels = p > 0 ? p : ddl_panels;  // 0: the pieces
      d.quadrature =
          p > 0 ? dem::DoubleLayer::Quadrature::panels : dem::DoubleLayer::Quadrature::pieces;
      w->set_double_layer(d);
      const auto q = dem::scaled_quadrature_error(*w, reference_panels, sigma);
      r += fmt::format("| {} | {:.2e} | {:.2e} | {:.2e} |\n", p > 0 ? std::to_string(p) : "pieces",
                       q.stress, q.force, q.torque);
    }
    // And what the stage's cutoff cost there, with the case's own quadrature (as each stage
    // records it).
    d.panels = ddl_panels;
    d.quadrature = ddl_quadrature;
    w->set_double_layer(d);
    const double p_cut = v.double_layer.cutoff_pressure_fraction * v.stages_pa[stage];
    const dem::CutoffCost cost = dem::cutoff_stress_error(*w, 0.1 * p_cut, sigma);
    r += std::isfinite(cost.stress_error)
             ? fmt::format(
                   "\nCutoff (where Pi falls to {:.3g} kPa): cutting instead where it "
                   "falls to {:.3g} kPa changes the double layer's sigma_yy by {:.2e} of "
                   "sigma_yy.\n",
                   p_cut / 1e3, cost.reference_pressure_pa / 1e3, cost.stress_error)
             : fmt::format(
                   "\nCutoff (where Pi falls to {:.3g} kPa): the periodic cell allows no "
                   "wider one, so its cost is not measured.\n",
                   p_cut / 1e3);
    r += "\n";
  }
  if (r.empty()) {
    throw InputError(
        fmt::format("{}: no checkpoint ({}); run the case first", variants.front().file, missing));
  }
  if (!missing.empty()) {
    r += fmt::format("(Variants without a checkpoint, such as {}, are left out.)\n", missing);
  }
  return r;
}

}  // namespace claydem::cases
