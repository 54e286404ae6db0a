#include "dem/generation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "dem/geometry.hpp"
#include "dem/neighbor.hpp"
#include "io/csv.hpp"
#include "core/error.hpp"

namespace claydem::dem {

double LengthDistribution::sample(std::mt19937_64& rng) const {
  double l = a;
  for (int tries = 0; tries < 1000; ++tries) {
    switch (kind) {
      case Kind::fixed:
        return a;
      case Kind::uniform:
        l = std::uniform_real_distribution<double>(a, b)(rng);
        break;
      case Kind::normal:
        l = std::normal_distribution<double>(a, b)(rng);
        break;
      case Kind::lognormal:
        l = a * std::exp(std::normal_distribution<double>(0.0, b)(rng));
        break;
    }
    if (l > 0.0 && l >= min_m && l <= max_m) return l;
  }
  throw InputError("length distribution: no sample within its truncation after 1000 tries");
}

double LengthDistribution::max_length_m() const {
  switch (kind) {
    case Kind::fixed:
      return a;
    case Kind::uniform:
      return b;
    default:
      return std::isfinite(max_m) ? max_m
                                  : (kind == Kind::normal ? a + 6 * b : a * std::exp(6 * b));
  }
}

double Orientation::sample(std::mt19937_64& rng) const {
  if (isotropic) return std::uniform_real_distribution<double>(0.0, M_PI)(rng);
  return mean_angle_rad +
         (spread_rad > 0 ? std::normal_distribution<double>(0.0, spread_rad)(rng) : 0.0);
}

Platelets random_sequential(size_t n, const PeriodicCell& cell, double thickness,
                            const LengthDistribution& lengths, const Orientation& orientation,
                            std::mt19937_64& rng, double gap_fraction, int max_attempts) {
  std::vector<double> drawn(n);
  for (auto& l : drawn) l = lengths.sample(rng);
  return random_sequential(drawn, cell, thickness, orientation, rng, gap_fraction, max_attempts);
}

Platelets random_sequential(const std::vector<double>& drawn, const PeriodicCell& cell,
                            double thickness, const Orientation& orientation, std::mt19937_64& rng,
                            double gap_fraction, int max_attempts) {
  const size_t n = drawn.size();
  Platelets p;
  std::uniform_real_distribution<double> ux(0.0, cell.width_m), uy(0.0, cell.height_m);
  const double clearance = thickness * (1.0 + gap_fraction);
  std::vector<Segment> placed;
  placed.reserve(n);
  // Placed platelets binned by centre, bins at least the longest platelet plus the clearance
  // wide: only the 3 x 3 bins around a trial (fewer, all of them, where the cell is under 3
  // bins across) can hold one it may touch. The test is the same as against every placed
  // platelet (and so is the sample, bit for bit: test
  // Generation.BinnedPlacementIsTheBruteForceOne), in O(N) instead of O(N^2).
  const double reach = *std::max_element(drawn.begin(), drawn.end()) + clearance;
  const int nx = std::max(1, static_cast<int>(cell.width_m / reach));
  const int ny = std::max(1, static_cast<int>(cell.height_m / reach));
  std::vector<std::vector<std::uint32_t>> bins(static_cast<size_t>(nx) * ny);
  for (size_t k = 0; k < n; ++k) {
    const double len = drawn[k];
    bool ok = false;
    for (int attempt = 0; attempt < max_attempts && !ok; ++attempt) {
      Segment s{{ux(rng), uy(rng)}, axis_of(orientation.sample(rng)), 0.5 * len};
      const int bx = std::min(nx - 1, static_cast<int>(s.center.x() / cell.width_m * nx));
      const int by = std::min(ny - 1, static_cast<int>(s.center.y() / cell.height_m * ny));
      ok = true;
      for (int dy = -1; dy < std::min(ny, 3) - 1 && ok; ++dy) {
        for (int dx = -1; dx < std::min(nx, 3) - 1 && ok; ++dx) {
          const auto& bin =
              bins[static_cast<size_t>((by + dy + ny) % ny) * nx + (bx + dx + nx) % nx];
          for (size_t c = 0; c < bin.size() && ok; ++c) {
            Segment o = placed[bin[c]];
            const Vec2 d = minimum_image(o.center - s.center, cell.width_m, cell.height_m);
            if (d.norm() > s.half_length_m + o.half_length_m + clearance) continue;
            o.center = s.center + d;
            ok = closest_points(s, o).distance_m >= clearance;
          }
        }
      }
      if (ok) {
        bins[static_cast<size_t>(by) * nx + bx].push_back(
            static_cast<std::uint32_t>(placed.size()));
        placed.push_back(s);
      }
    }
    if (!ok) {
      throw InputError(
          fmt::format("sample generation: could not place platelet {} of {} without "
                      "overlap in {} attempts; the cell is too full for random "
                      "placement (enlarge it, then compress)",
                      k + 1, n, max_attempts));
    }
  }
  p.resize(n);
  for (size_t k = 0; k < n; ++k) {
    p.position_m[k] = placed[k].center;
    p.angle_rad[k] = std::atan2(placed[k].axis.y(), placed[k].axis.x());
    p.length_m[k] = 2.0 * placed[k].half_length_m;
  }
  return p;
}

Platelets aligned_lattice(int columns, int rows, double length, double dx, double dy, double spread,
                          std::mt19937_64& rng, PeriodicCell& cell) {
  Platelets p;
  p.resize(static_cast<size_t>(columns) * rows);
  std::normal_distribution<double> tilt(0.0, spread);
  size_t k = 0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c, ++k) {
      // Alternate rows are offset by half a spacing, like bricks.
      p.position_m[k] = {(c + 0.5 * (r % 2) + 0.25) * dx, (r + 0.5) * dy};
      p.angle_rad[k] = spread > 0 ? tilt(rng) : 0.0;
      p.length_m[k] = length;
    }
  }
  cell.width_m = columns * dx;
  cell.height_m = rows * dy;
  return p;
}

Platelets parallel_stack(int rows, int columns, double length, double t, double d0, double end_gap,
                         PeriodicCell& cell) {
  Platelets p;
  p.resize(static_cast<size_t>(rows) * columns);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      const size_t k = static_cast<size_t>(columns) * r + c;
      p.position_m[k] = {(c + 0.5 + 0.5 * (r % 2)) * (length + end_gap), (r + 0.5) * (t + 2 * d0)};
      p.length_m[k] = length;
    }
  }
  cell.width_m = columns * (length + end_gap);
  cell.height_m = rows * (t + 2 * d0);
  return p;
}

Platelets read_configuration_csv(const std::string& path, const PeriodicCell& cell,
                                 double thickness_m) {
  const auto t = io::read_csv(path);
  const int cx = t.column("x_m"), cy = t.column("y_m"), ca = t.column("angle_rad"),
            cl = t.column("length_m");
  Platelets p;
  p.resize(t.rows.size());
  for (size_t k = 0; k < t.rows.size(); ++k) {
    const auto& row = t.rows[k];
    p.position_m[k] = {t.number(row, cx), t.number(row, cy)};
    p.angle_rad[k] = t.number(row, ca);
    p.length_m[k] = t.number(row, cl);
    if (!(p.length_m[k] > 0.0)) t.fail(row, cl, "must be positive (m)");
    // Inside the cell, in metres: a file written in nm puts its centres far outside.
    const double x = p.position_m[k].x(), y = p.position_m[k].y();
    if (x < 0.0 || x > cell.width_m) {
      t.fail(row, cx,
             fmt::format("{:g} m is outside the cell, [0, {:g}] m (positions in metres)", x,
                         cell.width_m));
    }
    if (y < 0.0 || y > cell.height_m) {
      t.fail(row, cy,
             fmt::format("{:g} m is outside the cell, [0, {:g}] m (positions in metres)", y,
                         cell.height_m));
    }
  }
  if (p.size() == 0) throw InputError(fmt::format("{}: no platelets", path));
  // No two may overlap by more than half the thickness: a run stops there (runaway overlap).
  NeighborList list;
  try {
    list.build(p, cell, 0.5 * thickness_m, 0.0);
  } catch (const InputError& e) {  // a cell too small for the file's platelets
    throw InputError(fmt::format("{}: {}", path, e.what()));
  }
  for (const auto& pair : list.pairs) {
    const Segment a = p.segment(pair.i);
    Segment b = p.segment(pair.j);
    b.center = a.center + minimum_image(b.center - a.center, cell.width_m, cell.height_m);
    const double d = closest_points(a, b).distance_m;
    if (d < 0.5 * thickness_m) {
      throw InputError(fmt::format(
          "{}: the platelets of lines {} and {} overlap by {:.3g} of the thickness ({:.4g} nm); "
          "at most 0.5 is allowed",
          path, t.rows[pair.i].line, t.rows[pair.j].line, 1.0 - d / thickness_m,
          thickness_m * 1e9));
    }
  }
  return p;
}

}  // namespace claydem::dem
