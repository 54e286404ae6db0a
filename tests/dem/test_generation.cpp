// Samples: random placement has no overlaps, honours the orientation law, and is reproducible
// from its seed; CSV configurations read back and bad rows are named.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "dem/generation.hpp"
#include "core/error.hpp"

using namespace claydem::dem;

namespace {
double order_parameter(const Platelets& p) {  // |<exp(2 i theta)>|: 0 isotropic, 1 aligned
  double c = 0, s = 0;
  for (double a : p.angle_rad) {
    c += std::cos(2 * a);
    s += std::sin(2 * a);
  }
  return std::hypot(c, s) / static_cast<double>(p.size());
}
}  // namespace

TEST(Generation, RandomSequentialHasNoOverlapsAndIsReproducible) {
  const double t = 1e-9;
  PeriodicCell cell{300e-9, 300e-9};
  LengthDistribution lengths;
  lengths.kind = LengthDistribution::Kind::lognormal;
  lengths.a = 20e-9;
  lengths.b = 0.3;
  lengths.min_m = 10e-9;
  lengths.max_m = 40e-9;
  std::mt19937_64 rng(9), again(9);
  const auto p = random_sequential(300, cell, t, lengths, Orientation{}, rng);
  const auto q = random_sequential(300, cell, t, lengths, Orientation{}, again);
  EXPECT_EQ(p.position_m, q.position_m);
  EXPECT_EQ(p.angle_rad, q.angle_rad);
  for (size_t i = 0; i < p.size(); ++i) {
    EXPECT_GE(p.length_m[i], 10e-9);
    EXPECT_LE(p.length_m[i], 40e-9);
    for (size_t j = i + 1; j < p.size(); ++j) {
      Segment a = p.segment(i), b = p.segment(j);
      b.center = a.center + minimum_image(b.center - a.center, cell.width_m, cell.height_m);
      EXPECT_GE(closest_points(a, b).distance_m, t);
    }
  }
  EXPECT_LT(order_parameter(p), 0.15);  // isotropic: ~1/sqrt(N)
}

// The placement bins the placed platelets; the oracle is the plain one, each trial tested
// against every placed platelet, with the same draws. They must agree bit for bit, on a cell
// many bins wide (a dense one, so trials are rejected often) and on one too narrow to bin.
TEST(Generation, BinnedPlacementIsTheBruteForceOne) {
  const double t = 1e-9, clearance = t * 1.05;
  for (const PeriodicCell cell : {PeriodicCell{400e-9, 400e-9}, PeriodicCell{60e-9, 3000e-9}}) {
    std::vector<double> drawn;
    std::mt19937_64 lengths_rng(3);
    std::uniform_real_distribution<double> ul(10e-9, 25e-9);
    for (int k = 0; k < 1500; ++k) drawn.push_back(ul(lengths_rng));
    std::mt19937_64 rng(11), oracle_rng(11);
    const auto p = random_sequential(drawn, cell, t, Orientation{}, rng);
    // The oracle, as random_sequential draws: x, y, then the angle, per attempt.
    std::uniform_real_distribution<double> ux(0.0, cell.width_m), uy(0.0, cell.height_m);
    std::vector<Segment> placed;
    long rejected = 0;
    for (double len : drawn) {
      for (bool ok = false; !ok;) {
        Segment s{
            {ux(oracle_rng), uy(oracle_rng)}, axis_of(Orientation{}.sample(oracle_rng)), 0.5 * len};
        ok = true;
        for (Segment o : placed) {
          o.center = s.center + minimum_image(o.center - s.center, cell.width_m, cell.height_m);
          if (closest_points(s, o).distance_m < clearance) ok = false;
        }
        if (ok)
          placed.push_back(s);
        else
          ++rejected;
      }
    }
    ASSERT_EQ(p.size(), placed.size());
    EXPECT_GT(rejected, 100);  // the test did reject trials
    for (size_t i = 0; i < p.size(); ++i) {
      ASSERT_EQ(p.position_m[i], placed[i].center) << "platelet " << i;
      ASSERT_EQ(p.length_m[i], 2.0 * placed[i].half_length_m);
    }
  }
}

TEST(Generation, AlignedWithSpread) {
  std::mt19937_64 rng(4);
  Orientation o;
  o.isotropic = false;
  o.mean_angle_rad = 0.3;
  o.spread_rad = 0.1;
  PeriodicCell cell{400e-9, 400e-9};
  LengthDistribution lengths;
  lengths.a = 20e-9;
  const auto p = random_sequential(200, cell, 1e-9, lengths, o, rng);
  double mean = 0;
  for (double a : p.angle_rad) mean += a;
  mean /= static_cast<double>(p.size());
  EXPECT_NEAR(mean, 0.3, 0.03);
  // For a normal spread s, <cos 2(theta - mean)> = exp(-2 s^2) = 0.980.
  EXPECT_NEAR(order_parameter(p), std::exp(-2 * 0.01), 0.01);
}

TEST(Generation, TooFullACellIsAClearError) {
  std::mt19937_64 rng(1);
  LengthDistribution lengths;
  lengths.a = 20e-9;
  EXPECT_THROW(
      random_sequential(5000, {60e-9, 60e-9}, 1e-9, lengths, Orientation{}, rng, 0.05, 200),
      claydem::InputError);
}

TEST(Generation, ConfigurationFromCsv) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto good = dir / "claydem_config_good.csv", bad = dir / "claydem_config_bad.csv";
  std::ofstream(good) << "x_m,y_m,angle_rad,length_m\n1e-8,2e-8,0.5,3e-8\n4e-8,5e-8,-0.1,2e-8\n";
  std::ofstream(bad) << "x_m,y_m,angle_rad,length_m\n1e-8,2e-8,0.5,3e-8\n4e-8,5e-8,-0.1,-2e-8\n";
  const PeriodicCell cell{2e-7, 2e-7};
  const double t = 1e-9;
  const auto p = read_configuration_csv(good.string(), cell, t);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.position_m[1], Vec2(4e-8, 5e-8));
  EXPECT_EQ(p.angle_rad[0], 0.5);
  auto error_of = [&](const std::string& rows) {
    std::ofstream(bad) << "x_m,y_m,angle_rad,length_m\n" << rows;
    try {
      read_configuration_csv(bad.string(), cell, t);
    } catch (const claydem::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(error_of("1e-8,2e-8,0.5,3e-8\n4e-8,5e-8,-0.1,-2e-8\n").find(":3: column 'length_m'"),
            std::string::npos);
  // A centre outside the cell (a file in nm, say) names its line and column.
  const std::string outside = error_of("1e-8,2e-8,0.5,3e-8\n40,5e-8,-0.1,2e-8\n");
  EXPECT_NE(outside.find(":3: column 'x_m': 40 m is outside the cell"), std::string::npos)
      << outside;
  EXPECT_NE(error_of("1e-8,-2e-8,0.5,3e-8\n").find(":2: column 'y_m'"), std::string::npos);
  // Overlaps: two parallel platelets with their axes 0.6 t apart (overlap 0.4 t) are allowed,
  // 0.4 t apart (0.6 t) are not; so are two crossing ones, across the periodic boundary too.
  EXPECT_EQ(error_of("5e-8,1e-7,0,3e-8\n6e-8,1.006e-7,0,3e-8\n"), "accepted");
  const std::string deep = error_of("5e-8,1e-7,0,3e-8\n6e-8,1.004e-7,0,3e-8\n");
  EXPECT_NE(deep.find("the platelets of lines 2 and 3 overlap by 0.6 of the thickness"),
            std::string::npos)
      << deep;
  const std::string crossing =
      error_of("1e-8,1e-7,0,3e-8\n1.5e-7,1e-7,0,3e-8\n1.99e-7,1e-7,1.5,3e-8\n");
  EXPECT_NE(crossing.find("lines 2 and 4 overlap by 1 of"), std::string::npos) << crossing;
  // A platelet longer than half the cell (the minimum image would no longer be the one image
  // within reach): the error names the file.
  const std::string longer = error_of("1e-7,1e-7,0,1.2e-7\n");
  EXPECT_EQ(longer.rfind(bad.string() + ": the periodic cell", 0), 0u) << longer;
  std::filesystem::remove(good);
  std::filesystem::remove(bad);
}
