// The Verlet list against an O(N^2) search, dense and dilute, aligned and random.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "dem/generation.hpp"
#include "dem/neighbor.hpp"

using namespace claydem::dem;

TEST(NeighborList, MatchesBruteForce) {
  const double t = 1e-9;
  for (int dense = 0; dense < 2; ++dense) {
    for (int aligned = 0; aligned < 2; ++aligned) {
      std::mt19937_64 rng(17 + 2 * dense + aligned);
      PeriodicCell cell{dense ? 220e-9 : 400e-9, dense ? 180e-9 : 400e-9};
      LengthDistribution lengths;
      lengths.kind = LengthDistribution::Kind::uniform;
      lengths.a = 10e-9;
      lengths.b = 30e-9;
      Orientation o;
      o.isotropic = !aligned;
      o.spread_rad = 0.1;
      auto p = random_sequential(dense ? 250 : 150, cell, t, lengths, o, rng, 0.0);
      NeighborList list;
      const double range = t, skin = 0.3 * t;
      list.build(p, cell, range, skin);
      const auto brute = brute_force_pairs(p, cell, range + skin);
      ASSERT_EQ(list.pairs.size(), brute.size()) << "dense " << dense << " aligned " << aligned;
      for (size_t k = 0; k < brute.size(); ++k) {
        EXPECT_EQ(list.pairs[k].i, brute[k].first);
        EXPECT_EQ(list.pairs[k].j, brute[k].second);
      }
      if (dense) {
        EXPECT_GT(brute.size(), 20u);
      }
      // Move every platelet a little (under the rebuild criterion): every pair now within the
      // range must still be listed.
      std::uniform_real_distribution<double> u(-1, 1);
      for (size_t i = 0; i < p.size(); ++i) {
        p.position_m[i] += Vec2(u(rng), u(rng)) * 0.05 * skin;
        p.angle_rad[i] += u(rng) * 0.05 * skin / p.length_m[i];
      }
      ASSERT_FALSE(list.needs_rebuild(p, cell));
      std::set<std::pair<std::uint32_t, std::uint32_t>> listed;
      for (const auto& pr : list.pairs) listed.insert({pr.i, pr.j});
      for (const auto& pr : brute_force_pairs(p, cell, range)) EXPECT_TRUE(listed.count(pr));
      // A large move must trigger a rebuild.
      p.position_m[0] += Vec2(skin, 0.0);
      EXPECT_TRUE(list.needs_rebuild(p, cell));
    }
  }
}
