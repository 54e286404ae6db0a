#pragma once
// Samples: random sequential placement without overlap, an aligned lattice (the benchmark
// scene), or a configuration read from CSV (docs/dem.md, "Samples").
#include <random>
#include <string>
#include <vector>

#include "dem/cell.hpp"
#include "dem/platelets.hpp"

namespace claydem::dem {

struct LengthDistribution {
  enum class Kind { fixed, uniform, normal, lognormal } kind = Kind::fixed;
  // fixed: a; uniform: [a, b]; normal: mean a, sd b (truncated to [min, max]);
  // lognormal: median a, log-sd b (truncated likewise).
  double a = 1e-7, b = 0.0;
  double min_m = 0.0, max_m = HUGE_VAL;
  double sample(std::mt19937_64& rng) const;
  double max_length_m() const;
};

struct Orientation {
  bool isotropic = true;
  double mean_angle_rad = 0.0;  // when aligned
  double spread_rad = 0.0;      // normal spread about the mean
  double sample(std::mt19937_64& rng) const;
};

// Places n platelets one by one at random positions, rejecting any closer than
// thickness * (1 + gap_fraction) to one already placed. Throws InputError when the cell is too
// full to place them in max_attempts tries each.
Platelets random_sequential(size_t n, const PeriodicCell& cell, double thickness_m,
                            const LengthDistribution& lengths, const Orientation& orientation,
                            std::mt19937_64& rng, double gap_fraction = 0.05,
                            int max_attempts = 10000);

// The same with the lengths given, one per platelet.
Platelets random_sequential(const std::vector<double>& lengths_m, const PeriodicCell& cell,
                            double thickness_m, const Orientation& orientation,
                            std::mt19937_64& rng, double gap_fraction = 0.05,
                            int max_attempts = 10000);

// rows x columns of platelets of one length, spaced dx along and dy across, each tilted by a
// normal spread (radians); returns the platelets and sets the cell to fit them.
Platelets aligned_lattice(int columns, int rows, double length_m, double dx_m, double dy_m,
                          double spread_rad, std::mt19937_64& rng, PeriodicCell& cell);

// An ordered stack of parallel platelets of one length: `columns` end to end per row with
// end_gap_m between them, alternate rows offset by half a platelet, rows 2 half_gap + t apart.
// Sets the cell to fit.
Platelets parallel_stack(int rows, int columns, double length_m, double thickness_m,
                         double half_gap_m, double end_gap_m, PeriodicCell& cell);

// Columns x_m, y_m, angle_rad, length_m; errors name the file, line and column. Centres must
// lie in the cell, and no two platelets may overlap by more than half the thickness.
Platelets read_configuration_csv(const std::string& path, const PeriodicCell& cell,
                                 double thickness_m);

}  // namespace claydem::dem
