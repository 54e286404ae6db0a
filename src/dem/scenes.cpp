#include "dem/scenes.hpp"

#include <cmath>

#include "dem/generation.hpp"
#include "pb/error.hpp"
#include "pb/pressure_law.hpp"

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

std::unique_ptr<World> ddl_benchmark_scene(int platelets, int threads, bool double_layer,
                                           unsigned seed) {
  if (platelets < 32) throw InputError("the double-layer benchmark needs at least 32 platelets");
  const double t = 1e-9, length = 10 * t, sigma = 1e5;
  pb::Fluid fluid;
  fluid.ions = pb::parse_electrolyte("NaCl", 1e-3);
  auto law = std::make_shared<pb::TabulatedPressureLaw>(
      pb::TabulatedPressureLaw::exact(fluid, pb::Surface::from_cec(1.0, 800.0)));
  const double d = pb::half_gap_for_pressure(*law, sigma, law->min_half_gap_m(), law->max_half_gap_m());
  const int columns = std::max(4, static_cast<int>(std::lround(std::sqrt(platelets / 2.0))));
  const int rows = std::max(24, (platelets + columns - 1) / columns);
  std::mt19937_64 rng(seed);
  PeriodicCell cell;
  Platelets p = aligned_lattice(columns, rows, length, length + 1.2 * t, t + 2 * d, M_PI / 180.0,
                                rng, cell);
  p.resize(static_cast<size_t>(platelets));
  ContactLaw law_c;
  law_c.friction = 0.3;
  law_c.damping_ratio = 0.1;
  Numerics num;
  num.damping = Damping::local;
  num.damping_coefficient = 0.7;
  num.threads = threads;
  auto w = std::make_unique<World>(std::move(p), cell, t, 2750.0, law_c, num);
  if (double_layer) {
    DoubleLayer ddl;
    ddl.law = law;
    ddl.cutoff_half_gap_m = pb::half_gap_for_pressure(*law, 1e-3 * sigma, law->min_half_gap_m(),
                                                      law->max_half_gap_m());
    ddl.floor_half_gap_m = 0.05e-9;
    ddl.panels = 2;  // 8 rays per face over 10 nm
    w->set_double_layer(ddl);
  }
  w->set_height_control(HeightControl::strain_rate);
  w->cell().strain_rate_per_s = -1e-6 / w->time_step_s();
  return w;
}

}  // namespace claydem::dem
