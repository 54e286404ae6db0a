#include "dem/scenes.hpp"

#include <cmath>
#include <functional>

#include "dem/generation.hpp"
#include "core/error.hpp"
#include "pb/pressure_law.hpp"

namespace claydem::dem {

namespace {
constexpr double kThickness = 1e-9, kLength = 10 * kThickness;

// The brick lattice both scenes share: N platelets of length 10 t, columns 11.2 t apart, rows
// row_spacing apart, 1 degree tilt spread; contact law and local damping as documented in
// bench/README.md; compressed at 1 % vertical strain per 10^4 steps.
std::unique_ptr<World> lattice_world(int platelets, int threads, double row_spacing_m,
                                     unsigned seed, int max_interval,
                                     const std::function<void(World&)>& before_strain = {}) {
  // rows = 2 columns keeps the cell roughly square in nm.
  const int columns = std::max(4, static_cast<int>(std::lround(std::sqrt(platelets / 2.0))));
  const int rows = std::max(24, (platelets + columns - 1) / columns);
  std::mt19937_64 rng(seed);
  PeriodicCell cell;
  Platelets p = aligned_lattice(columns, rows, kLength, kLength + 1.2 * kThickness, row_spacing_m,
                                M_PI / 180.0, rng, cell);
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
  num.double_layer_max_interval = max_interval;
  auto w = std::make_unique<World>(std::move(p), cell, kThickness, 2750.0, law, num);
  if (before_strain) before_strain(*w);
  w->set_height_control(HeightControl::strain_rate);
  w->cell().strain_rate_per_s = -1e-6 / w->time_step_s();
  return w;
}
}  // namespace

std::unique_ptr<World> contact_benchmark_scene(int platelets, int threads, unsigned seed) {
  if (platelets < 32) throw InputError("the contact benchmark needs at least 32 platelets");
  return lattice_world(platelets, threads, 0.99 * kThickness, seed, 1);
}

std::unique_ptr<World> ddl_benchmark_scene(int platelets, int threads, bool double_layer,
                                           unsigned seed, DoubleLayer::Quadrature quadrature,
                                           int max_interval, DoubleLayer::Pair pair) {
  if (platelets < 32) throw InputError("the double-layer benchmark needs at least 32 platelets");
  const double sigma = 1e5;
  pb::Fluid fluid;
  fluid.ions = pb::parse_electrolyte("NaCl", 1e-3);
  auto law = std::make_shared<pb::TabulatedPressureLaw>(
      pb::TabulatedPressureLaw::exact(fluid, pb::Surface::from_cec(1.0, 800.0)));
  auto gap_for = [&](double p) {
    return pb::half_gap_for_pressure(*law, p, law->min_half_gap_m(), law->max_half_gap_m());
  };
  const double d = gap_for(sigma);
  return lattice_world(platelets, threads, kThickness + 2 * d, seed, max_interval, [&](World& w) {
    if (!double_layer) return;
    DoubleLayer ddl;
    ddl.law = law;
    ddl.cutoff_half_gap_m = gap_for(1e-3 * sigma);
    ddl.floor_half_gap_m = 0.05e-9;
    ddl.panels = 2;  // 8 rays per face over 10 nm
    ddl.quadrature = quadrature;
    ddl.pair = pair;
    w.set_double_layer(ddl);
  });
}

}  // namespace claydem::dem
