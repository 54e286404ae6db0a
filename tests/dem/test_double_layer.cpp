// The double layer in the DEM against the PB module: a parallel stack of long platelets set at
// the Gouy-Chapman spacing, Pi(d) = sigma_v, must carry sigma_v through its double layers
// (virial stress) and hold the void ratio e = 2d/t, within 0.5 %. (The full loading path
// through stages is issue 4's remaining work: see docs/dem.md.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "dem/oedometer.hpp"
#include "pb/pressure_law.hpp"

using namespace claydem;
using namespace claydem::dem;

namespace {
constexpr double kT = 1e-9, kL = 1e-6, kRho = 2750.0;

struct StackCase {
  const char* electrolyte;
  double eps_r;
};

// rows of three platelets of length L end to end (1.5 t gaps), alternate rows offset by L/2,
// rows 2 d0 + t apart.
World parallel_stack(int rows, double d0, std::shared_ptr<const pb::PressureLaw> law) {
  const double gap = 1.5 * kT, width = 3 * (kL + gap);
  Platelets p;
  p.resize(3 * rows);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < 3; ++c) {
      const size_t k = 3 * r + c;
      p.position_m[k] = {(c + 0.5 + 0.5 * (r % 2)) * (kL + gap), (r + 0.5) * (kT + 2 * d0)};
      p.length_m[k] = kL;
    }
  ContactLaw contact;
  contact.friction = 0.0;  // the verification switches friction off
  contact.normal_stiffness_pa = 1e7;  // never engaged: the double layer keeps the plates apart
  contact.tangential_stiffness_pa = 5e6;
  contact.damping_ratio = 0.3;
  Numerics num;
  num.damping = Damping::local;
  num.damping_coefficient = 0.7;
  World w(p, {width, rows * (kT + 2 * d0)}, kT, kRho, contact, num);
  DoubleLayer ddl;
  ddl.law = std::move(law);
  ddl.cutoff_half_gap_m = 3 * d0;
  ddl.floor_half_gap_m = 0.05e-9;
  w.set_double_layer(ddl);
  return w;
}
}  // namespace

class ParallelStack : public ::testing::TestWithParam<StackCase> {};

TEST_P(ParallelStack, ReproducesGouyChapmanVoidRatio) {
  pb::Fluid fluid;
  fluid.eps_r = GetParam().eps_r;
  fluid.ions = pb::parse_electrolyte(GetParam().electrolyte, 0.0);
  const pb::Surface surface = pb::Surface::from_cec(1.0, 800.0);
  auto table = std::make_shared<pb::TabulatedPressureLaw>(pb::TabulatedPressureLaw::exact(fluid, surface));
  auto theory_d = [&](double sigma) {
    return pb::half_gap_for_pressure(*table, sigma, table->min_half_gap_m(), table->max_half_gap_m());
  };
  for (double sigma : {1e4, 1e6}) {
    const double d = theory_d(sigma);
    // Enough rows that the cell is more than twice the double layer's reach at this stage's
    // cutoff (where Pi falls to 1e-3 sigma).
    const double reach = 2 * theory_d(1e-3 * sigma) + 2.5 * kT;
    const int rows = std::max(16, static_cast<int>(std::ceil(2.2 * reach / (2 * d + kT))));
    World w = parallel_stack(rows, d, table);
    // The double layers alone carry the load: the virial stress is Pi(d) up to the end gaps
    // (3 gaps of 1.5 t per 3 L of row: 0.15 %).
    EXPECT_NEAR(w.stress().yy / sigma, 1.0, 0.005) << GetParam().electrolyte << " at " << sigma;
    StageControl control;
    control.min_steps = 400;
    control.max_steps = 2000;
    control.check_every = 200;
    control.servo_tolerance = 0.005;
    const StageRecord r = run_stage(w, 0, sigma, control);
    EXPECT_TRUE(r.converged) << GetParam().electrolyte << " at " << sigma << " Pa";
    EXPECT_NEAR(r.void_ratio / (2 * d / kT), 1.0, 0.005)
        << GetParam().electrolyte << " eps " << GetParam().eps_r << " at " << sigma << " Pa";
    EXPECT_LT(r.contact_share, 1e-9);
    EXPECT_NEAR(r.sigma_h_pa, 0.0, 1e-6 * sigma);  // no lateral stress in a flat stack
    for (double g : r.face_gaps_m) EXPECT_GT(g, 1.9 * d * 0.99);  // nearest gaps are 2d
  }
}

INSTANTIATE_TEST_SUITE_P(Fluids, ParallelStack,
                         ::testing::Values(StackCase{"NaCl:1e-4", 78.54}, StackCase{"NaCl:1e-3", 78.54},
                                           StackCase{"NaCl:1e-2", 78.54}, StackCase{"CaCl2:1e-3", 78.54},
                                           StackCase{"NaCl:1e-3", 40.0}));
