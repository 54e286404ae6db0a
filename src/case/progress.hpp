#pragma once
// The state a restart needs, beside the world's own checkpoint: progress.bin (the stage
// records and snapshots so far, and where the current stage stands) and the checkpoint pair
// (world.ckpt and progress.bin, bound by the world's size and hash) that a kill at any point
// leaves whole (docs/user-guide.md, "Restarts").
#include <cstdint>
#include <string>
#include <vector>

#include "case/spec.hpp"
#include "dem/oedometer.hpp"
#include "dem/world.hpp"

namespace claydem::cases {

// The configuration at the end of a stage, kept for results.h5 and the pictures.
struct Snapshot {
  int stage = 0;
  long step = 0;
  double time_s = 0, width_m = 0, height_m = 0, sigma_xx_pa = 0, sigma_yy_pa = 0;
  std::vector<double> x, y, angle, length;
  std::vector<int> contacts;  // pairs i, j
};

Snapshot take_snapshot(const dem::World& w, int stage);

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
  // Version 5: the threads the run used (for the record: a run is the same bits on any
  // thread count, docs/numerics.md "Threads"), and the
  // world.ckpt this progress goes with: its size and FNV-1a hash, checked by a restart.
  int threads = 0;
  std::uint64_t world_size = 0, world_hash = 0;
  // Version 6: the fingerprint of the sample the run began from (sample_fingerprint; 0 where
  // an earlier version wrote none), which `claydem compare` checks to pair two runs.
  std::uint64_t sample_hash = 0;
  // Version 7: the hash of the case without its step budget (restart_hash; 0 where an earlier
  // version wrote none) and that budget, so that a restart may raise or lower it.
  std::uint64_t restart_hash = 0;
  long max_steps_per_stage = 0;
};

// The FNV-1a hash of a world's cell (width, height) and platelets (positions, angles,
// lengths, as their bits): which sample a run placed. A random sample's cell follows the
// stage list, so the same seed under another stages_kpa is another sample (docs/cases.md).
std::uint64_t sample_fingerprint(const dem::World& w);

// progress.bin, written atomically; a damaged or foreign file is an InputError that names it
// and advises --fresh.
void save_progress(const Progress& pr, const std::string& path);
Progress load_progress(const std::string& path);

// Whether a run with this progress may go on under s: the same case (the hash of its case.toml
// text and variant), or one that differs from it only in comments, layout or
// numerics.max_steps_per_stage (the hash of its TOML values without that key, which progress
// files of version 7 hold).
bool restartable(const Progress& pr, const CaseSpec& s);
// Stamps pr with s's hashes and budget (a run begun, or a restart that goes on under s).
void stamp_case(Progress& pr, const CaseSpec& s);

// Whether a finished run's report is missing or older than its progress file (a run killed
// between its last checkpoint and its report).
bool outputs_behind(const std::string& dir);

// Writes dir/checkpoint/world.ckpt (the bytes `world`) and progress.bin (pr, which is given
// the world's size and hash) so that a kill at any point leaves one good pair.
void save_checkpoint_pair(const std::string& dir, const std::string& world, Progress& pr);

// The world.ckpt bytes that a progress (its world size and hash) goes with; with repair (a
// restart, which holds the folder's lock) a killed writer's leftovers are put right.
std::string bound_world_bytes(const std::string& dir, std::uint64_t size, std::uint64_t hash,
                              bool repair);

}  // namespace claydem::cases
