#include "dem/neighbor.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace claydem::dem {
namespace {

// Segment distance between i and the image of j nearest i.
double pair_distance(const Platelets& p, const PeriodicCell& cell, size_t i, size_t j) {
  Segment a = p.segment(i), b = p.segment(j);
  b.center = a.center + minimum_image(b.center - a.center, cell.width_m, cell.height_m);
  return closest_points(a, b).distance_m;
}

}  // namespace

void NeighborList::build(const Platelets& p, const PeriodicCell& cell, double range, double skin) {
  range_m = range;
  skin_m = skin;
  const size_t n = p.size();
  // Two segments closer than D have centres within (Lx_i + Lx_j)/2 + D in x (Lx = L |cos|),
  // likewise in y: the reach of the list in each direction.
  const Vec2 extent_m = p.max_projected_length_m();
  reach_x_m = extent_m.x() + range + skin;
  reach_y_m = extent_m.y() + range + skin;
  // The minimum image is the only image within reach only if the cell is twice the reach.
  if (cell.width_m <= 2.0 * reach_x_m || cell.height_m <= 2.0 * reach_y_m) {
    throw InputError(
        fmt::format("the periodic cell ({:.4g} x {:.4g} m) must exceed twice the platelets' "
                    "reach ({:.4g} m across, {:.4g} m up: projected length plus interaction "
                    "range and skin); enlarge the cell or shorten the platelets",
                    cell.width_m, cell.height_m, reach_x_m, reach_y_m));
  }
  const int nx = std::max(1, static_cast<int>(cell.width_m / reach_x_m));
  const int ny = std::max(1, static_cast<int>(cell.height_m / reach_y_m));
  std::vector<int> head(static_cast<size_t>(nx) * ny, -1), next(n, -1), cell_of(n);
  for (size_t i = 0; i < n; ++i) {
    double fx = p.position_m[i].x() / cell.width_m, fy = p.position_m[i].y() / cell.height_m;
    fx -= std::floor(fx);
    fy -= std::floor(fy);
    const int cx = std::min(nx - 1, static_cast<int>(fx * nx));
    const int cy = std::min(ny - 1, static_cast<int>(fy * ny));
    cell_of[i] = cy * nx + cx;
  }
  for (size_t k = n; k-- > 0;) {  // reverse, so each cell's chain is in increasing index
    next[k] = head[cell_of[k]];
    head[cell_of[k]] = static_cast<int>(k);
  }
  // Segments once per platelet (not a sincos per candidate pair).
  std::vector<Segment> seg(n);
  for (size_t i = 0; i < n; ++i) seg[i] = p.segment(i);
  const double cutoff = range + skin;
  std::vector<NeighborPair> fresh;
  fresh.reserve(pairs.size() + n);
  std::vector<std::uint32_t> found;
  std::vector<int> around;
  for (size_t i = 0; i < n; ++i) {
    const int cx = cell_of[i] % nx, cy = cell_of[i] / nx;
    around.clear();
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        around.push_back(((cy + dy + ny) % ny) * nx + (cx + dx + nx) % nx);
    std::sort(around.begin(), around.end());
    around.erase(std::unique(around.begin(), around.end()), around.end());
    found.clear();
    for (int c : around) {
      for (int j = head[c]; j >= 0; j = next[j]) {
        if (static_cast<size_t>(j) <= i) continue;
        const Vec2 d = minimum_image(seg[j].center - seg[i].center, cell.width_m, cell.height_m);
        const double reach_ij = seg[i].half_length_m + seg[j].half_length_m + cutoff;
        if (d.squaredNorm() >= reach_ij * reach_ij) continue;  // centres too far apart
        Segment b = seg[j];
        b.center = seg[i].center + d;
        if (closest_points(seg[i], b).distance_m < cutoff) found.push_back(j);
      }
    }
    std::sort(found.begin(), found.end());
    for (auto j : found) fresh.push_back({static_cast<std::uint32_t>(i), j, 0, {}});
  }
  // Carry histories over: both lists are sorted by (i, j).
  size_t k = 0;
  for (auto& f : fresh) {
    while (k < pairs.size() && (pairs[k].i < f.i || (pairs[k].i == f.i && pairs[k].j < f.j))) ++k;
    if (k < pairs.size() && pairs[k].i == f.i && pairs[k].j == f.j) f.history = pairs[k].history;
  }
  pairs = std::move(fresh);
  reference_position_m = p.position_m;
  reference_angle_rad = p.angle_rad;
  reference_height_m = cell.height_m;
  ++builds;
}

bool NeighborList::needs_rebuild(const Platelets& p, const PeriodicCell& cell, int threads) const {
  if (reference_position_m.size() != p.size()) return true;
  double worst = 0.0;
  const long n = static_cast<long>(p.size());
#pragma omp parallel for num_threads(std::max(1, threads)) reduction(max : worst) schedule(static)
  for (long i = 0; i < n; ++i) {
    worst = std::max(worst,
                     end_displacement_m(i, p.position_m[i], p.angle_rad[i], p.length_m[i], cell));
  }
  return rebuild_due(worst, cell);
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> brute_force_pairs(const Platelets& p,
                                                                       const PeriodicCell& cell,
                                                                       double range) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = i + 1; j < p.size(); ++j)
      if (pair_distance(p, cell, i, j) < range) out.emplace_back(i, j);
  return out;
}

}  // namespace claydem::dem
