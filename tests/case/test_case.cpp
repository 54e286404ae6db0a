// The case library's own arithmetic against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "case/model.hpp"
#include "io/hash.hpp"

using claydem::cases::compression_index;

// On an exact line e = a - Cc log10(sigma) the least-squares slope is Cc, stages outside
// 100-1000 kPa (by target) do not count, and the unloading branch is ignored.
TEST(CompressionIndex, ExactOnALineOverTheLoadingBranch) {
  std::vector<double> target = {5e4, 1e5, 2e5, 4e5, 8e5, 1.6e6, 4e5};
  std::vector<double> sigma = target, e;
  sigma[1] = 0.9998e5;  // a stage ending just below its target still belongs to it
  for (double s : sigma) e.push_back(7.0 - 2.5 * std::log10(s));
  e.back() = 100.0;  // unloading: must not enter
  e.front() = -50.0;  // below the range: must not enter
  EXPECT_NEAR(compression_index(target, sigma, e), 2.5, 1e-12);
}

TEST(CompressionIndex, NeedsTwoStagesInTheRange) {
  EXPECT_TRUE(std::isnan(compression_index({1e5}, {1e5}, {3.0})));
  EXPECT_TRUE(std::isnan(compression_index({2e6, 4e6}, {2e6, 4e6}, {3.0, 2.0})));
}

// Stages are chosen by their target: one that ended at 99.98 kPa is the 100 kPa stage (chosen
// by measured stress it would drop out, leaving one stage and no Cc).
TEST(CompressionIndex, ChoosesStagesByTarget) {
  const double cc = compression_index({1e5, 2e5}, {0.9998e5, 2e5}, {10.0, 9.0});
  EXPECT_NEAR(cc, 1.0 / (std::log10(2e5) - std::log10(0.9998e5)), 1e-12);
}

// The hash a progress file keeps of its case.toml: FNV-1a 64 against the published test
// vectors of its authors (so it cannot drift with a library, as std::hash may).
TEST(CaseHash, Fnv1a64MatchesThePublishedVectors) {
  EXPECT_EQ(claydem::io::fnv1a_64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(claydem::io::fnv1a_64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(claydem::io::fnv1a_64("foobar"), 0x85944171f73967e8ull);
}
