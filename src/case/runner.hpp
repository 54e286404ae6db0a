#pragma once
// `claydem run`: a case's variants through their stages, with progress, checkpoints, Ctrl-C,
// restart, and the result folder (docs/user-guide.md, "Reading the results").
#include <string>
#include <vector>

#include "case/spec.hpp"

namespace claydem::cases {

struct RunOptions {
  std::string out_dir;  // "": CASE_DIR/results
  int threads = 0;      // 0: the case's numerics.threads, else all cores
  bool restart = false;
  bool fresh = false;  // discard an unfinished run's checkpoint
  bool quiet = false;
  // Run only these variants of a sweep (by folder name, as `key=value`, or by the variant's
  // label); the others' result folders are kept. Empty: every variant.
  std::vector<std::string> variants;
};

// Returns the exit status: 0 done, 130 interrupted (checkpoint written), 3 diverged.
int run_case(const std::vector<CaseSpec>& variants, const RunOptions& options);

// The parallel-plate theory at the stages of every variant, as CSV text.
std::string theory_csv(const std::vector<CaseSpec>& variants);

// A short account of what a case will run (for `claydem validate`).
// With warnings: for each variant with a double layer whose shortest platelet is shorter than
// the length below which the DEM's pair force is more than 5 % off the 2D PB's (the map of
// docs/validation.md, "The DEM pair force against the 2D PB solve"), a line that says so.
std::string describe_case(const std::vector<CaseSpec>& variants,
                          std::vector<std::string>* warnings = nullptr);

// `claydem quadrature`: at each variant's last checkpoint under out_dir ("": CASE_DIR/results),
// the double layer's quadrature error with each number of panels against `reference_panels`,
// as a Markdown table (docs/numerics.md, "Quadrature error"). InputError without checkpoints.
std::string quadrature_report(const std::vector<CaseSpec>& variants, const std::string& out_dir,
                              const std::vector<int>& panels, int reference_panels, int threads);

}  // namespace claydem::cases
