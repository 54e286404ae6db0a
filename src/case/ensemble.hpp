#pragma once
// Ensembles (docs/user-guide.md, "Ensembles"): the variants of a sweep that differ only in
// sample.seed are samples of one random assembly. Per stage, their void ratio, K0 and Cc (the
// secant slope from the previous stage) as mean, standard deviation, standard error and the
// 95 % Student-t interval; and the paired comparison of two ensembles that share seeds
// (`claydem compare`).
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "case/progress.hpp"
#include "case/spec.hpp"

namespace claydem::cases {

// The two-sided 95 % quantile of Student's t with df degrees of freedom (GSL).
double student_t975(int df);

// Mean, SD (n - 1), SE = SD / sqrt(n) and mean -+ t975(n - 1) SE of the finite values of x;
// with fewer than two, SD, SE and the interval are NaN (and everything with none).
struct Summary {
  int n = 0;
  double mean = NAN, sd = NAN, se = NAN, lo = NAN, hi = NAN;
};
Summary summarize(const std::vector<double>& x);

struct EnsembleStage {
  int stage = 0;  // 1-based, as in the tables
  double target_kpa = 0.0, sigma_v_kpa = 0.0;  // sigma_v: the seeds' mean
  int seeds = 0, converged = 0;
  Summary void_ratio, k0, cc;  // cc: NaN at the first stage
};
struct Ensemble {
  std::string group;  // the other swept keys, "key=value,..." ("" when only the seed is swept)
  std::vector<unsigned> seeds;
  std::vector<EnsembleStage> stages;
};

// The ensembles of a sweep over sample.seed: one per value of the other swept keys, over the
// variants that ran (runs[k] empty: not run); each stage over the seeds that reached it. Empty
// when sample.seed is not swept.
std::vector<Ensemble> ensembles_of(const std::vector<CaseSpec>& variants,
                                   const std::vector<std::optional<Progress>>& runs);

// ensemble.csv: one row per ensemble and stage.
std::string ensemble_csv_text(const std::vector<Ensemble>& ensembles);
// The report's section on them (Markdown).
std::string ensemble_report_text(const std::vector<Ensemble>& ensembles);

// `claydem compare`: the paired relative difference (e_B - e_A) / e_A per stage over the seeds
// that both runs (results folders of sweeps over sample.seed, read from their sweep.csv) hold,
// each run narrowed to the variants whose swept keys take the values in select_a / select_b
// ("key=value", the key's last part or its full path). Returns the table as text (Markdown);
// writes it as CSV to csv_path unless that is empty. InputError (naming the file, the line or
// the key) for what cannot be compared. The runs pair only where each seed placed the same
// sample in both (the sample column of sweep.csv): where it did not, `warning` says so, and
// so does the table.
struct Comparison {
  std::string markdown;
  std::string warning;  // empty unless some seed placed two different samples
};
Comparison compare_runs(const std::string& run_a, const std::vector<std::string>& select_a,
                         const std::string& run_b, const std::vector<std::string>& select_b,
                         const std::string& csv_path);

}  // namespace claydem::cases
