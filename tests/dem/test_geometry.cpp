// Geometry kernels against brute-force sampling on many random pairs, with the degenerate
// cases (parallel, collinear, crossing, touching) drawn on purpose.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dem/geometry.hpp"

using namespace claydem::dem;

namespace {
double brute_distance(const Segment& a, const Segment& b, int n = 400) {
  // Exact distance from each sampled point of a to segment b (a point-segment distance is a
  // clamped projection), minimised over the samples, and the same the other way round.
  double best = HUGE_VAL;
  for (int k = 0; k <= n; ++k) {
    const double s = -a.half_length_m + 2 * a.half_length_m * k / n;
    const Vec2 p = a.point(s);
    best = std::min(best, (p - b.point(closest_arc_position(b, p))).norm());
    const double t = -b.half_length_m + 2 * b.half_length_m * k / n;
    const Vec2 q = b.point(t);
    best = std::min(best, (q - a.point(closest_arc_position(a, q))).norm());
  }
  return best;
}

Segment random_segment(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1), len(0.05, 1.0), ang(0, 2 * M_PI);
  return {{u(rng), u(rng)}, axis_of(ang(rng)), len(rng)};
}
}  // namespace

TEST(Geometry, ClosestPointsMatchBruteForceOnRandomPairs) {
  std::mt19937_64 rng(1);
  for (int k = 0; k < 3000; ++k) {
    const Segment a = random_segment(rng), b = random_segment(rng);
    const auto c = closest_points(a, b);
    const double brute = brute_distance(a, b);
    // The kernel can only be better than sampling, and sampling is within the sample spacing.
    EXPECT_LE(c.distance_m, brute + 1e-12);
    EXPECT_GE(c.distance_m, brute - 2 * (a.half_length_m + b.half_length_m) / 400.0 - 1e-12);
    EXPECT_NEAR(c.distance_m, (c.point_a - c.point_b).norm(), 1e-14);
    EXPECT_LE(std::abs(c.s_a), a.half_length_m + 1e-15);
    EXPECT_LE(std::abs(c.s_b), b.half_length_m + 1e-15);
  }
}

TEST(Geometry, DegenerateCases) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1, 1), len(0.05, 1.0), ang(0, 2 * M_PI);
  for (int k = 0; k < 2000; ++k) {
    const double angle = ang(rng);
    Segment a{{u(rng), u(rng)}, axis_of(angle), len(rng)};
    Segment b = a;
    b.half_length_m = len(rng);
    const Vec2 normal(-a.axis.y(), a.axis.x());
    switch (k % 4) {
      case 0:  // parallel, offset along and across
        b.center = a.center + u(rng) * a.axis + 0.3 * u(rng) * normal;
        b.axis = (k % 8 == 0) ? a.axis : Vec2(-a.axis);
        break;
      case 1:  // collinear
        b.center = a.center + 2 * u(rng) * a.axis;
        break;
      case 2:  // crossing at a random interior point of both
        b.axis = axis_of(angle + 0.1 + 2.9 * std::abs(u(rng)));
        b.center =
            a.point(0.9 * u(rng) * a.half_length_m) - 0.9 * u(rng) * b.half_length_m * b.axis;
        break;
      case 3:  // touching: an end of b exactly on a
        b.axis = axis_of(angle + 1.0 + u(rng));
        b.center = a.point(0.9 * u(rng) * a.half_length_m) + b.half_length_m * b.axis;
        break;
    }
    const auto c = closest_points(a, b);
    const double brute = brute_distance(a, b, 2000);
    EXPECT_LE(c.distance_m, brute + 1e-12) << "case " << k % 4;
    EXPECT_GE(c.distance_m, brute - 2 * (a.half_length_m + b.half_length_m) / 2000.0 - 1e-12);
    if (k % 4 >= 2) {
      EXPECT_NEAR(c.distance_m, 0.0, 1e-12) << "case " << k % 4;
    }
  }
}

TEST(Geometry, FacingRegionMatchesProjectionSampling) {
  std::mt19937_64 rng(3);
  for (int k = 0; k < 1000; ++k) {
    const Segment a = random_segment(rng), b = random_segment(rng);
    const FacingRegion f = facing_region(a, b);
    // Brute force: project sampled points of b on a's axis, intersect with a's extent.
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int m = 0; m <= 1000; ++m) {
      const double s =
          (b.point(-b.half_length_m + 2 * b.half_length_m * m / 1000.0) - a.center).dot(a.axis);
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
    lo = std::max(lo, -a.half_length_m);
    hi = std::min(hi, a.half_length_m);
    if (lo > hi) {
      EXPECT_TRUE(f.empty());
    } else {
      EXPECT_NEAR(f.s_min, lo, 1e-12);
      EXPECT_NEAR(f.s_max, hi, 1e-12);
    }
  }
}

TEST(Geometry, MinimumImage) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-10, 10);
  for (int k = 0; k < 1000; ++k) {
    const Vec2 d(u(rng), u(rng));
    const Vec2 m = minimum_image(d, 3.0, 2.0);
    EXPECT_LE(std::abs(m.x()), 1.5 + 1e-12);
    EXPECT_LE(std::abs(m.y()), 1.0 + 1e-12);
    // Same point modulo the lattice.
    EXPECT_NEAR(std::remainder(m.x() - d.x(), 3.0), 0.0, 1e-9);
    EXPECT_NEAR(std::remainder(m.y() - d.y(), 2.0), 0.0, 1e-9);
  }
}
