#include "dem/scenes.hpp"

#include <cmath>

#include "dem/generation.hpp"
#include "pb/error.hpp"

namespace claydem::dem {

std::unique_ptr<World> contact_benchmark_scene(int platelets, int threads, unsigned seed) {
  if (platelets < 32) throw InputError("the contact benchmark needs at least 32 platelets");
  const double t = 1e-9, length = 10 * t;
  // rows = 2 columns keeps the cell roughly square in nm (each column is 11.2 t wide).
  const int columns = std::max(4, static_cast<int>(std::lround(std::sqrt(platelets / 2.0))));
  const int rows = std::max(24, (platelets + columns - 1) / columns);
  std::mt19937_64 rng(seed);
  PeriodicCell cell;
  Platelets p =
      aligned_lattice(columns, rows, length, length + 1.2 * t, 0.99 * t, M_PI / 180.0, rng, cell);
  p.resize(static_cast<size_t>(platelets));  // drop the tail of the last row
  ContactLaw law;
  law.normal_stiffness_pa = 1e9;
  law.tangential_stiffness_pa = 5e8;
  law.friction = 0.3;
  law.damping_ratio = 0.1;
  Numerics num;
  num.damping = Damping::local;
  num.damping_coefficient = 0.7;
  num.threads = threads;
  auto w = std::make_unique<World>(std::move(p), cell, t, 2750.0, law, num);
  w->set_height_control(HeightControl::strain_rate);
  // 1 % vertical strain per 10^4 steps.
  w->cell().strain_rate_per_s = -1e-6 / w->time_step_s();
  return w;
}

}  // namespace claydem::dem
