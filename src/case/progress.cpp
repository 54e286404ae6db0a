#include "case/progress.hpp"

#include <fmt/format.h>

#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <sstream>
#include <system_error>

#include <toml++/toml.h>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/binary.hpp"
#include "io/hash.hpp"

namespace claydem::cases {
namespace fs = std::filesystem;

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

std::uint64_t sample_fingerprint(const dem::World& w) {
  std::string bytes;
  const auto put = [&](double v) { bytes.append(reinterpret_cast<const char*>(&v), sizeof v); };
  put(w.cell().width_m);
  put(w.cell().height_m);
  const auto& p = w.platelets();
  for (size_t i = 0; i < p.size(); ++i) {
    put(p.position_m[i].x());
    put(p.position_m[i].y());
    put(p.angle_rad[i]);
    put(p.length_m[i]);
  }
  return io::fnv1a_64(bytes);
}

namespace {

// Version 5 ends with the FNV-1a hash of everything before it (a damaged file is refused);
// version 6 adds the sample's fingerprint, version 7 the case's hash without its step budget.
constexpr char kProgressMagic[16] = "claydem-prog-v7";
constexpr char kProgressMagicV6[16] = "claydem-prog-v6";
constexpr char kProgressMagicV5[16] = "claydem-prog-v5";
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
void serialize(Archive& ar, Progress& pr, int version = 7) {
  ar.value(pr.case_hash);
  ar.value(pr.next_stage);
  ar.value(pr.wall_s);
  if (version >= 5) {
    ar.value(pr.threads);
    ar.value(pr.world_size);
    ar.value(pr.world_hash);
  }
  if (version >= 6) ar.value(pr.sample_hash);
  if (version >= 7) {
    ar.value(pr.restart_hash);
    ar.value(pr.max_steps_per_stage);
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

}  // namespace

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
  const int version = io::magic_version(bytes, {{kProgressMagic, 7},
                                                {kProgressMagicV6, 6},
                                                {kProgressMagicV5, 5},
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
  if (pr.max_steps_per_stage < 0) {
    throw damaged("negative step budget");
  }
  return pr;
}

namespace {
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

// The TOML of the case without numerics.max_steps_per_stage, in toml++'s own layout (keys
// sorted, no comments), and the variant. The text parsed when the case was read, so it parses.
std::uint64_t restart_hash(const CaseSpec& s) {
  toml::table root = toml::parse(s.source_text, s.file);
  if (toml::table* numerics = root["numerics"].as_table()) numerics->erase("max_steps_per_stage");
  std::ostringstream text;
  text << root;
  return io::fnv1a_64(text.str() + "\n#variant " + s.variant);
}

}  // namespace

bool restartable(const Progress& pr, const CaseSpec& s) {
  return same_case(pr.case_hash, s) || (pr.restart_hash != 0 && pr.restart_hash == restart_hash(s));
}

void stamp_case(Progress& pr, const CaseSpec& s) {
  pr.case_hash = case_hash(s);
  pr.restart_hash = restart_hash(s);
  pr.max_steps_per_stage = s.numerics.stage.max_steps;
}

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

}  // namespace claydem::cases
