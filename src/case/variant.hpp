#pragma once
// One variant of a case through its stages: the world built or restored from its checkpoint,
// each stage run with progress lines and timed checkpoints, the tables after every stage, the
// figures and report.md at the end (docs/user-guide.md, "Running a case").
#include <mutex>
#include <string>

#include "case/model.hpp"
#include "case/spec.hpp"

namespace claydem::cases {

enum class Outcome { done, interrupted, diverged, bad_input };

struct VariantRun {
  const CaseSpec& spec;
  const Model& model;  // built once by run_case
  std::string dir;
  int threads;
  bool restart;
  bool quiet;
  std::mutex& print_mutex;
  std::string rank;  // "rank K of N" under MPI (run.log names it), else ""
  std::string restart_command;  // what run.log says continues an interrupted run
};

// Runs (or, with restart, continues) the variant in v.dir. A stop asked for by
// request_stop_on_signals' handlers ends it as Outcome::interrupted with a checkpoint; a
// divergence as Outcome::diverged with the last good checkpoint kept. InputError found mid-run
// propagates after the completed stages are written.
Outcome run_variant(const VariantRun& v);

// Ctrl-C and SIGTERM (a batch scheduler's time limit) ask every running variant to checkpoint
// and stop; a second one kills at once. restore_signals puts the defaults back.
void request_stop_on_signals();
void restore_signals();
bool stop_requested();
int stop_signal();  // SIGINT or SIGTERM, 0 if none came

// A variant's result folder under out: out itself for a case with one variant, else
// out/key=value__key=value (characters awkward in a path made '_').
std::string variant_dir(const std::string& out, const CaseSpec& s);

}  // namespace claydem::cases
