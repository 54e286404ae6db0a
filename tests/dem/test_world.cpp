// The DEM engine against physics: conservation in a collision, the restitution of a linear
// spring-dashpot, the Coulomb threshold, energy drift of a free assembly, the stress servo on a
// parallel stack, and bit-identical restarts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "dem/generation.hpp"
#include "dem/oedometer.hpp"
#include "dem/scenes.hpp"
#include "dem/world.hpp"

using namespace claydem::dem;

namespace {
constexpr double kT = 1e-9;      // thickness, m
constexpr double kL = 10e-9;     // length, m
constexpr double kRho = 2750.0;  // kg/m^3

Platelets pair_of(Vec2 a, double angle_a, Vec2 b, double angle_b, double length = kL) {
  Platelets p;
  p.resize(2);
  p.position_m = {a, b};
  p.angle_rad = {angle_a, angle_b};
  p.length_m = {length, length};
  return p;
}

ContactLaw frictionless(double damping = 0.0) {
  ContactLaw law;
  law.normal_stiffness_pa = 1e9;
  law.tangential_stiffness_pa = 5e8;
  law.friction = 0.0;
  law.damping_ratio = damping;
  return law;
}

double total_momentum_x(const World& w) {
  double m = 0;
  for (size_t i = 0; i < w.platelets().size(); ++i)
    m += w.platelets().mass_kg_per_m[i] * w.platelets().velocity_m_per_s[i].x();
  return m;
}
}  // namespace

// End-to-end collision of two collinear platelets: momentum and energy are conserved.
TEST(World, HeadOnCollisionConservesMomentumAndEnergy) {
  auto p = pair_of({40e-9, 50e-9}, 0.0, {40e-9 + kL + 1.2 * kT, 50e-9}, 0.0);
  p.velocity_m_per_s = {Vec2(1.0, 0.0), Vec2(-0.5, 0.0)};
  Numerics num;
  num.time_step_factor = 0.05;
  World w(p, {100e-9, 100e-9}, kT, kRho, frictionless(), num);
  const double e0 = w.platelets().kinetic_energy_j_per_m();
  const double p0 = total_momentum_x(w);
  w.run(4000);
  EXPECT_EQ(w.coordination(), 0.0) << "still in contact";
  EXPECT_LT(w.platelets().velocity_m_per_s[0].x(), 0.0) << "they must have bounced";
  EXPECT_NEAR(total_momentum_x(w) / p0, 1.0, 1e-12);
  EXPECT_NEAR(w.platelets().kinetic_energy_j_per_m() / e0, 1.0, 1e-5);
  // Equal masses, elastic: the velocities swap.
  EXPECT_NEAR(w.platelets().velocity_m_per_s[0].x(), -0.5, 1e-3);
  EXPECT_NEAR(w.platelets().velocity_m_per_s[1].x(), 1.0, 1e-3);
}

// With a dashpot the contact ends when the force returns to zero (no attraction):
// tan(omega_d t_c) = -2 z sqrt(1 - z^2) / (1 - 2 z^2), e = |delta'(t_c)| / v0.
TEST(World, RestitutionOfLinearSpringDashpot) {
  for (double zeta : {0.1, 0.3, 0.6}) {
    auto p = pair_of({40e-9, 50e-9}, 0.0, {40e-9 + kL + 1.05 * kT, 50e-9}, 0.0);
    p.velocity_m_per_s = {Vec2(1.0, 0.0), Vec2(-1.0, 0.0)};
    Numerics num;
    num.time_step_factor = 0.02;
    World w(p, {100e-9, 100e-9}, kT, kRho, frictionless(zeta), num);
    w.run(6000);
    const double e =
        (w.platelets().velocity_m_per_s[1].x() - w.platelets().velocity_m_per_s[0].x()) / 2.0;
    const double wd = std::sqrt(1 - zeta * zeta);
    // omega_d t_c in (pi/2, pi): the force vanishes while the platelets separate.
    const double phase = M_PI + std::atan(-2 * zeta * wd / (1 - 2 * zeta * zeta));
    const double tc = phase / wd;  // in units of 1/omega
    // delta'(t) / v0 = e^{-z t} (cos(wd t) - z/wd sin(wd t))
    const double expected =
        -std::exp(-zeta * tc) * (std::cos(wd * tc) - zeta / wd * std::sin(wd * tc));
    EXPECT_NEAR(e, expected, 2e-3) << "zeta " << zeta;
  }
}

// A platelet pressed on a much heavier one by F_N starts to slide exactly when the tangential
// load exceeds mu F_N.
TEST(World, SlidingStartsAtTheCoulombThreshold) {
  const double mu = 0.4, fn = 1e-3;  // N/m
  for (double ratio : {0.98, 1.02}) {
    ContactLaw law = frictionless();
    law.friction = mu;
    // Start at the equilibrium overlap of the two contact points (fn/2 each).
    const double overlap = fn / (2 * law.normal_stiffness_pa);
    auto p = pair_of({50e-9, 50e-9}, 0.0, {50e-9 + 1e-9, 50e-9 + kT - overlap}, 0.0);
    Numerics num;
    num.damping = Damping::local;  // settles the elastic response to the sudden load
    num.damping_coefficient = 0.2;
    World w(p, {100e-9, 100e-9}, kT, kRho, law, num);
    w.platelets().mass_kg_per_m[0] *= 1e12;  // the base barely moves
    w.platelets().inertia_kg_m[0] *= 1e12;
    w.platelets().external_force_n_per_m[1] = Vec2(ratio * mu * fn, -fn);
    w.refresh_forces();
    const double x0 = w.platelets().position_m[1].x();
    const long steps = 4000;
    w.run(steps / 2);
    const double x_half = w.platelets().position_m[1].x();
    w.run(steps / 2);
    const double moved = w.platelets().position_m[1].x() - x0;
    if (ratio < 1) {
      // Stuck: after the elastic response to the sudden load it does not move at all.
      EXPECT_NEAR(w.platelets().position_m[1].x(), x_half, 1e-18);
      EXPECT_LT(moved, 0.01 * kT);
    } else {
      // Sliding: accelerates at (1 - alpha) (F_T - mu F_N) / m under local damping alpha.
      const double m = w.platelets().mass_kg_per_m[1];
      const double time = steps * w.time_step_s();
      const double slide = 0.5 * 0.8 * (ratio - 1) * mu * fn / m * time * time;
      EXPECT_GT(moved, 0.5 * slide);
      EXPECT_LT(moved, 1.5 * slide);
      EXPECT_GT(moved - (x_half - x0), 2.0 * (x_half - x0)) << "not accelerating";
    }
  }
}

// A free, undamped, frictionless assembly: total energy (kinetic + contact) drifts by less
// than 1e-6 relative over 1e5 steps at time_step_factor 0.0125 (measured: 9e-6 at 0.05,
// 1.6e-6 at 0.025; the error of velocity Verlet per collision scales as (omega dt)^2).
TEST(World, EnergyDriftOfFreeAssembly) {
  std::mt19937_64 rng(11);
  PeriodicCell cell{200e-9, 200e-9};
  LengthDistribution lengths;
  lengths.a = kL;
  auto p = random_sequential(150, cell, kT, lengths, Orientation{}, rng);
  std::normal_distribution<double> v(0.0, 1.0);
  for (size_t i = 0; i < p.size(); ++i) {
    p.velocity_m_per_s[i] = Vec2(v(rng), v(rng));
    p.angular_velocity_rad_per_s[i] = v(rng) / kL;
  }
  Numerics num;
  num.time_step_factor = 0.0125;  // omega_max dt = 0.025: energy error ~ (omega dt)^2 per collision
  World w(p, cell, kT, kRho, frictionless(), num);
  const double e0 = w.platelets().kinetic_energy_j_per_m() + w.potential_energy_j_per_m();
  long contacts_seen = 0;
  double worst = 0;
  for (int block = 0; block < 100; ++block) {
    w.run(1000);
    contacts_seen += w.contact_count();
    const double e = w.platelets().kinetic_energy_j_per_m() + w.potential_energy_j_per_m();
    worst = std::max(worst, std::abs(e / e0 - 1));
  }
  EXPECT_GT(w.neighbors().builds, 10);
  EXPECT_GT(contacts_seen, 0) << "no collisions: the test would prove nothing";
  EXPECT_LT(worst, 1e-6);
  RecordProperty("worst_relative_energy_error", std::to_string(worst));
}

namespace {
// rows of two platelets each (length just under W/2), stacked face to face; returns the world.
World parallel_stack(int rows, double gap_fraction, ContactLaw law, Numerics num) {
  const double width = 2 * (kL + 1.5 * kT) + 1e-12;
  Platelets p;
  p.resize(2 * rows);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < 2; ++c) {
      const size_t k = 2 * r + c;
      p.position_m[k] = {(c + 0.5) * width / 2, (r + 0.5) * kT * (1 + gap_fraction)};
      p.length_m[k] = kL;
    }
  }
  PeriodicCell cell{width, std::max(rows * kT * (1 + gap_fraction), 2.05 * (kL + 1.3 * kT))};
  // Height must hold the stack and satisfy the minimum-image rule: stacks need many rows.
  cell.height_m = rows * kT * (1 + gap_fraction);
  return World(p, cell, kT, kRho, law, num);
}
}  // namespace

// The servo on a sample that answers a strain step at once, sigma -> sigma - M T strain (the
// affine response of a stiff, contact-bound sample, where M = 2200 was measured in the
// quickstart's last stage). With the nominal gain one full-rate step overshoots by three times
// the error: the loop flipped between +-servo_band every step for 45000 steps. With the gain
// capped by the measured stiffness the error falls by exactly one half each step, the
// discrete loop's closed form for a gain of 0.5 / (M dt).
TEST(StressServo, StiffSampleConvergesInsteadOfFlipping) {
  const double target = 1.6e5, dt = 1e-12, m = 2200.0;
  for (bool capped : {false, true}) {
    StressServo servo;
    servo.target_sigma_yy_pa = target;
    servo.max_strain_rate_per_s = 3.0 / (m * dt) * 0.05;  // full rate at servo_band 0.05
    servo.proportional_per_s = servo.max_strain_rate_per_s / 0.05;
    double sigma = 0.9 * target;  // 10 % below: full rate at first
    std::vector<double> error;
    for (int n = 0; n < 80; ++n) {
      // Uncapped: the servo's law before the stiffness estimate, to show the test's sample
      // does flip without it.
      const double rate =
          capped ? servo.update(sigma, dt)
                 : std::clamp(-servo.proportional_per_s * (target - sigma) / target,
                              -servo.max_strain_rate_per_s, servo.max_strain_rate_per_s);
      sigma -= m * target * rate * dt;
      error.push_back(sigma / target - 1.0);
    }
    if (!capped) {
      // A limit cycle at the clamp: |error| stays at the band's size, its sign flipping.
      EXPECT_GT(std::abs(error.back()), 0.04);
      EXPECT_LT(error[error.size() - 1] * error[error.size() - 2], 0.0);
    } else {
      EXPECT_LT(std::abs(error.back()), 1e-12);
      // (From the third step, once the first full-rate step has been measured, until the
      // error nears the rounding of sigma.)
      for (size_t n = 2; n < 25; ++n) EXPECT_NEAR(error[n + 1] / error[n], 0.5, 1e-6) << n;
    }
  }
}

// A parallel stack compressed by the servo reaches the target stress within 0.1 %, and its
// height is the elastic one: each platelet pair carries sigma W / 2 on two springs.
TEST(World, ServoCompressesParallelStackToTarget) {
  ContactLaw law = frictionless(0.5);
  Numerics num;
  num.damping = Damping::local;
  num.damping_coefficient = 0.7;
  num.time_step_factor = 0.2;
  const int rows = 30;
  World w = parallel_stack(rows, 0.05, law, num);
  const double target = 2e5;  // Pa
  w.set_height_control(HeightControl::stress_servo);
  w.servo().target_sigma_yy_pa = target;
  w.servo().proportional_per_s = 2e8;
  w.servo().integral_per_s2 = 0.0;
  w.servo().max_strain_rate_per_s = 1e8;
  for (int k = 0; k < 200 && !(std::abs(w.stress().yy / target - 1) < 1e-4 &&
                               w.platelets().kinetic_energy_j_per_m() < 1e-30);
       ++k) {
    w.run(500);
  }
  EXPECT_NEAR(w.stress().yy / target, 1.0, 1e-3);
  const double overlap = target * w.cell().width_m / 2 / (2 * law.normal_stiffness_pa);
  EXPECT_NEAR(w.cell().height_m / (rows * (kT - overlap)), 1.0, 1e-3);
  // Face-to-face contacts carry no spurious torque: the platelets stay flat.
  for (double a : w.platelets().angle_rad) EXPECT_NEAR(a, 0.0, 1e-6);
}

namespace {
// A random sample of 8-12 nm platelets with random velocities, frictional contacts (mu 0.5),
// local damping and the stress servo at 100 kPa (rate limit and gain `servo_rate_per_s`).
struct ServoScene {
  Platelets platelets;
  PeriodicCell cell;
  ContactLaw law;
  World make(int threads, Solver solver, double servo_rate_per_s) const {
    Numerics num;
    num.threads = threads;
    num.damping = Damping::local;
    num.damping_coefficient = 0.1;
    num.solver = solver;
    World w(platelets, cell, kT, kRho, law, num);
    w.set_height_control(HeightControl::stress_servo);
    w.servo().target_sigma_yy_pa = 1e5;
    w.servo().proportional_per_s = servo_rate_per_s;
    w.servo().integral_per_s2 = 1e16;
    w.servo().max_strain_rate_per_s = servo_rate_per_s;
    return w;
  }
};

ServoScene servo_scene(int n, double side_m, unsigned seed) {
  std::mt19937_64 rng(seed);
  ServoScene s;
  s.cell = {side_m, side_m};
  LengthDistribution lengths;
  lengths.kind = LengthDistribution::Kind::uniform;
  lengths.a = 8e-9;
  lengths.b = 12e-9;
  s.platelets = random_sequential(n, s.cell, kT, lengths, Orientation{}, rng);
  std::normal_distribution<double> v(0.0, 1.0);
  for (auto& x : s.platelets.velocity_m_per_s) x = Vec2(v(rng), v(rng));
  s.law = frictionless(0.2);
  s.law.friction = 0.5;
  return s;
}
}  // namespace

// 2N steps equal N steps, checkpoint, restart in a fresh world, N steps: bit for bit.
TEST(World, RestartIsBitIdentical) {
  const ServoScene scene = servo_scene(120, 120e-9, 5);
  for (int run = 0; run < 4; ++run) {
    const int threads = 1 + run % 2;
    const Solver solver = run < 2 ? Solver::dynamics : Solver::fire;
    auto make = [&] { return scene.make(threads, solver, 1e7); };
    World straight = make();
    straight.run(3000);
    World first = make();
    first.run(1500);
    const auto path =
        std::filesystem::temp_directory_path() / ("claydem_ckpt_" + std::to_string(threads));
    first.save_checkpoint(path.string());
    World resumed = make();
    resumed.load_checkpoint(path.string());
    resumed.run(1500);
    std::filesystem::remove(path);
    // Equal states write equal files: no uninitialised padding reaches a checkpoint.
    auto bytes_of = [&](const World& w) {
      w.save_checkpoint(path.string());
      std::ifstream in(path, std::ios::binary);
      std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      std::filesystem::remove(path);
      return s;
    };
    EXPECT_TRUE(bytes_of(straight) == bytes_of(resumed));
    // (FIRE moves the platelets less far in the same steps: one rebuild.)
    EXPECT_GT(straight.neighbors().builds, solver == Solver::fire ? 0 : 2);
    EXPECT_EQ(resumed.step_count(), straight.step_count());
    const auto& a = straight.platelets();
    const auto& b = resumed.platelets();
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.position_m.data(), b.position_m.data(), a.size() * sizeof(Vec2)), 0);
    EXPECT_EQ(
        std::memcmp(a.velocity_m_per_s.data(), b.velocity_m_per_s.data(), a.size() * sizeof(Vec2)),
        0);
    EXPECT_EQ(std::memcmp(a.angle_rad.data(), b.angle_rad.data(), a.size() * sizeof(double)), 0);
    EXPECT_EQ(straight.cell().height_m, resumed.cell().height_m);
    EXPECT_EQ(straight.stress().yy, resumed.stress().yy);
    if (solver == Solver::fire) {  // FIRE's own state travels too
      EXPECT_EQ(straight.fire_state().dt_factor, resumed.fire_state().dt_factor);
      EXPECT_EQ(straight.fire_state().resets, resumed.fire_state().resets);
      EXPECT_GT(straight.fire_state().resets, 0);
    }
  }
}

// The thread count changes no bit of a run (docs/numerics.md, "Threads"): 400 platelets (two
// blocks of the fixed-order sums) with friction, the servo and either solver, on 1, 2 and 3
// threads, end in the same state. (The contacts' per-thread buffers and OpenMP reductions
// moved the quickstart's e by up to 6 % between 1 and 2 threads.)
TEST(World, ThreadCountChangesNoBit) {
  const ServoScene scene = servo_scene(400, 125e-9, 7);
  for (const Solver solver : {Solver::dynamics, Solver::fire}) {
    auto run = [&](int threads) {
      World w = scene.make(threads, solver, 1e10);
      w.run(2000);
      return w;
    };
    const auto one = run(1);
    EXPECT_GT(one.coordination(), 0.3);  // the contacts are engaged
    for (int threads : {2, 3}) {
      const auto other = run(threads);
      const auto& a = one.platelets();
      const auto& b = other.platelets();
      ASSERT_EQ(a.size(), b.size());
      EXPECT_EQ(std::memcmp(a.position_m.data(), b.position_m.data(), a.size() * sizeof(Vec2)), 0)
          << threads << " threads";
      EXPECT_EQ(std::memcmp(a.angle_rad.data(), b.angle_rad.data(), a.size() * sizeof(double)), 0);
      EXPECT_EQ(one.cell().height_m, other.cell().height_m);
      EXPECT_EQ(one.stress().yy, other.stress().yy);
    }
  }
}

// A near-parallel pair carried by two points stays so up to twice parallel_sine, and a pair
// that comes into contact between the two is carried by one: the choice cannot flip at every
// step for a pair resting at the threshold (it did, and FIRE never settled).
TEST(Contact, TwoPointChoiceHasHysteresis) {
  ContactLaw law = frictionless();
  const double sine = 1.5 * law.parallel_sine, angle = std::asin(sine);
  PairState s;
  s.a = {Vec2(0.0, 0.0), axis_of(0.0), 0.5 * kL};
  s.b = {Vec2(0.0, 0.7 * kT), axis_of(angle), 0.5 * kL};
  s.mass_a = s.mass_b = 1.0;
  auto points = [&](ContactHistory& h) {
    PairForce f;
    contact_force(law, kT, 1e-12, s, h, f);
    return f.contact_points;
  };
  ContactHistory fresh;
  EXPECT_EQ(points(fresh), 1);
  EXPECT_EQ(fresh.two_points, 0);
  ContactHistory carried;
  carried.two_points = 1;
  EXPECT_EQ(points(carried), 2);
  EXPECT_EQ(carried.two_points, 1);
  // Beyond twice the threshold it lets go.
  s.b.axis = axis_of(std::asin(2.5 * law.parallel_sine));
  EXPECT_EQ(points(carried), 1);
  EXPECT_EQ(carried.two_points, 0);
}

TEST(World, DivergenceStopsWithADiagnostic) {
  auto p = pair_of({40e-9, 50e-9}, 0.0, {40e-9 + kL + 1.05 * kT, 50e-9}, 0.0);
  p.velocity_m_per_s = {Vec2(2000.0, 0.0), Vec2(-2000.0, 0.0)};  // far too fast for these springs
  World w(p, {100e-9, 100e-9}, kT, kRho, frictionless(), Numerics{});
  EXPECT_THROW(w.run(2000), DivergenceError);
}

// A stage that cannot converge (a kinetic-energy bound of zero) spends exactly its budget,
// checked every check_every steps and at the budget itself: 1000 steps with checks every
// 300, not 1200. It is reported as not converged, with the steps the world took. The monitor
// is not called at the budget, where no step is left to interrupt.
TEST(Stage, SpendsExactlyItsBudgetWhenItDoesNotConverge) {
  auto w = claydem::dem::contact_benchmark_scene(64, 1);
  claydem::dem::StageControl control;
  control.max_kinetic_energy_ratio = 0.0;
  control.min_steps = 0;
  control.check_every = 300;
  control.max_steps = 1000;
  const long before = w->step_count();
  int checks = 0;
  const auto r = claydem::dem::run_stage(
      *w, 0, 1e5, control, [&](const claydem::dem::World&, const claydem::dem::StageRecord&) {
        ++checks;
        return false;
      });
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.steps, 1000);
  EXPECT_EQ(w->step_count() - before, 1000);
  EXPECT_EQ(checks, 3);  // at 300, 600 and 900
}

// A stage interrupted at any check the monitor sees, and resumed from the checkpoint taken
// there, ends with the record of the stage never interrupted: the same steps, ratios and
// state. The monitor sees no check at the budget: a stage interrupted there resumed with no
// step left and recorded zero ratios (a SIGTERM in a stage's last check did that).
namespace {
// A stage that runs its whole budget of 1000 steps, checked every 300.
claydem::dem::StageControl budget_stage() {
  claydem::dem::StageControl control;
  control.max_kinetic_energy_ratio = 0.0;
  control.min_steps = 0;
  control.check_every = 300;
  control.max_steps = 1000;
  return control;
}
// The contact lattice, stirred: a kinetic energy to report.
std::unique_ptr<claydem::dem::World> stirred_lattice() {
  auto w = claydem::dem::contact_benchmark_scene(64, 1);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> v(0.0, 1.0);
  for (auto& x : w->platelets().velocity_m_per_s) x = Vec2(v(rng), v(rng));
  return w;
}
}  // namespace

TEST(Stage, ResumedAtAnyCheckEndsWithTheRecordOfOneNeverInterrupted) {
  claydem::dem::StageControl control = budget_stage();
  auto straight_world = stirred_lattice();
  const auto straight = claydem::dem::run_stage(*straight_world, 0, 1e5, control);
  ASSERT_GT(straight.kinetic_energy_ratio, 0.0);
  for (int stop_at = 1;; ++stop_at) {
    SCOPED_TRACE(stop_at);
    auto w = stirred_lattice();
    std::string saved;
    int checks = 0;
    const auto first = claydem::dem::run_stage(
        *w, 0, 1e5, control,
        [&](const claydem::dem::World& world, const claydem::dem::StageRecord&) {
          if (++checks < stop_at) return false;
          saved = world.checkpoint_bytes();
          return true;
        });
    if (!first.interrupted) {
      EXPECT_EQ(stop_at, 4);  // interrupted at 300, 600 and 900
      break;
    }
    auto resumed_world = stirred_lattice();
    resumed_world->load_checkpoint_bytes(saved, "checkpoint");
    const auto resumed = claydem::dem::run_stage(*resumed_world, 0, 1e5, control, {},
                                                 claydem::dem::resume_point(first));
    EXPECT_EQ(resumed.steps, straight.steps);
    EXPECT_EQ(resumed.unbalanced_force_ratio, straight.unbalanced_force_ratio);
    EXPECT_EQ(resumed.unbalanced_torque_ratio, straight.unbalanced_torque_ratio);
    EXPECT_EQ(resumed.max_force_ratio, straight.max_force_ratio);
    EXPECT_EQ(resumed.kinetic_energy_ratio, straight.kinetic_energy_ratio);
    EXPECT_EQ(resumed.void_ratio, straight.void_ratio);
    EXPECT_EQ(resumed.sigma_v_pa, straight.sigma_v_pa);
    EXPECT_EQ(resumed.converged, straight.converged);
  }
}

// A restart may lower the step budget below the steps a stage has spent: the stage then ends
// at once, but with one check of where it stands (not the zero ratios of no check).
TEST(Stage, ResumedPastALoweredBudgetIsCheckedWithoutAStep) {
  claydem::dem::StageControl control = budget_stage();
  auto w = stirred_lattice();
  std::string saved;
  int checks = 0;
  const auto first = claydem::dem::run_stage(
      *w, 0, 1e5, control, [&](const claydem::dem::World& world, const claydem::dem::StageRecord&) {
        if (++checks < 3) return false;
        saved = world.checkpoint_bytes();
        return true;
      });
  ASSERT_TRUE(first.interrupted);
  ASSERT_EQ(first.steps, 900);
  ASSERT_GT(first.unbalanced_force_ratio, 0.0);
  auto resumed_world = stirred_lattice();
  resumed_world->load_checkpoint_bytes(saved, "checkpoint");
  control.max_steps = 600;
  const auto resumed = claydem::dem::run_stage(*resumed_world, 0, 1e5, control, {},
                                               claydem::dem::resume_point(first));
  EXPECT_EQ(resumed.steps, 900);
  EXPECT_FALSE(resumed.converged);
  EXPECT_EQ(resumed.unbalanced_force_ratio, first.unbalanced_force_ratio);
  EXPECT_EQ(resumed.kinetic_energy_ratio, first.kinetic_energy_ratio);
  EXPECT_EQ(resumed.void_ratio, first.void_ratio);
}
