// The 2D Poisson-Boltzmann solve between finite platelets (pb/finite_pair.hpp) against
// independent oracles: brute-force Delaunay checks, the exact 1D solution between long plates,
// Newton's third law, the free energy's own derivative, and the order of convergence.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pb/delaunay.hpp"
#include "core/error.hpp"
#include "pb/finite_pair.hpp"
#include "pb/plate_pair.hpp"

using namespace claydem::pb;

namespace {
Fluid nacl(double conc_mol_per_l) {
  Fluid f;
  f.ions = parse_electrolyte("NaCl", conc_mol_per_l);
  return f;
}
const Surface kMontmorillonite = Surface::from_cec(1.0, 800.0);
}  // namespace

// Every triangle is anticlockwise and its circumcircle holds no other point (brute force), and
// the triangles tile the hull: the unit square, with its corners among the points.
TEST(Delaunay, EmptyCircumcirclesAndTheHullTiled) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Point2> p = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int i = 0; i < 600; ++i) p.push_back({u(rng), u(rng)});
  for (int i = 1; i < 20; ++i) p.push_back({i / 20.0, 0.0});  // collinear on the hull
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) p.push_back({0.3 + 0.01 * i, 0.3 + 0.01 * j});  // cocircular
  const auto tris = delaunay(p);
  double area = 0.0;
  int violations = 0;
  for (const auto& t : tris) {
    const Point2 &a = p[t[0]], &b = p[t[1]], &c = p[t[2]];
    const double twice = orient(a, b, c);
    ASSERT_GT(twice, 0.0);
    area += 0.5 * twice;
    // circumcentre
    const double d = 2.0 * twice;
    const double a2 = a.x * a.x + a.y * a.y, b2 = b.x * b.x + b.y * b.y, c2 = c.x * c.x + c.y * c.y;
    const double ux = (a2 * (b.y - c.y) + b2 * (c.y - a.y) + c2 * (a.y - b.y)) / d;
    const double uy = (a2 * (c.x - b.x) + b2 * (a.x - c.x) + c2 * (b.x - a.x)) / d;
    const double r2 = (a.x - ux) * (a.x - ux) + (a.y - uy) * (a.y - uy);
    for (size_t k = 0; k < p.size(); ++k) {
      if (static_cast<int>(k) == t[0] || static_cast<int>(k) == t[1] || static_cast<int>(k) == t[2])
        continue;
      const double q2 = (p[k].x - ux) * (p[k].x - ux) + (p[k].y - uy) * (p[k].y - uy);
      if (q2 < r2 * (1.0 - 1e-9)) ++violations;
    }
  }
  EXPECT_EQ(violations, 0);
  EXPECT_NEAR(area, 1.0, 1e-12);
  // Euler: a triangulation of n points with h on the hull has 2n - 2 - h triangles. The hull
  // holds the 4 corners and the 19 points on the lower side.
  EXPECT_EQ(static_cast<long>(tris.size()), 2 * static_cast<long>(p.size()) - 2 - 23);
}

// Two long parallel platelets (L = 20.8 Debye lengths at 0.1 M) reproduce the exact 1D
// midplane potential and pressure at their centre, for both boundary conditions.
TEST(FinitePair, LongParallelPlateletsMatchTheExact1dSolutionAtTheCentre) {
  const double h = 1e-9, t = 1e-9, length = 20e-9;
  for (const Surface& s : {kMontmorillonite, Surface::potential(-0.1)}) {
    const Fluid f = nacl(0.1);
    const FinitePairProblem problem(f, s, {length, t, 0.0, t + 2 * h, 0.0});
    PlatePairSolver exact(f, s);
    const auto one = exact.solve(h);
    PairMeshOptions mesh;
    mesh.refinement = 0.5;
    mesh.grading = 0.1;  // a pointwise check needs a finer middle of the gap than a force
    const auto field = problem.solve(mesh);
    const Point2 centre{0.0, 0.5 * (t + 2 * h) * problem.kappa_per_m()};
    EXPECT_NEAR(field.potential_at(centre) * problem.thermal_voltage_v() /
                    one.midplane_potential_v, 1.0, 0.005) << s.describe();
    EXPECT_NEAR(field.normal_stress_yy_at(centre) * exact.pressure_scale_pa() / one.pressure_pa,
                1.0, 0.005) << s.describe();
    // And the force is P (L + 2 delta), with an end length delta below a Debye length.
    const double delta = 0.5 * (field.forces(1, 0).fy_n_per_m / one.pressure_pa - length);
    EXPECT_LT(std::abs(delta), f.debye_length_m()) << s.describe();
  }
}

// An isolated platelet feels no net force or torque: through a motion field that is not
// centred on the platelet (so symmetry alone cannot make the sum vanish), the stress integral
// is zero to discretisation error, against the force of a close pair.
TEST(FinitePair, IsolatedPlateletFeelsNoForce) {
  const Fluid f = nacl(1e-3);
  const double debye = f.debye_length_m();
  const FinitePairProblem far(f, kMontmorillonite, {20e-9, 1e-9, 0.0, 25 * debye, 0.4});
  const FinitePairProblem near(f, kMontmorillonite, {20e-9, 1e-9, 0.0, 5e-9, 0.0});
  const double scale = near.solve({}).forces(1, 0).fy_n_per_m;
  const auto field = far.solve({});
  const Rect& b = far.rects()[1];
  const Point2 c{b.c.x + 0.7, b.c.y - 0.4};
  const double r1 = std::hypot(b.half_length + 0.7, b.half_thickness + 0.4) + 0.5, r2 = r1 + 2.5;
  for (int component = 0; component < 3; ++component) {
    std::vector<Point2> theta(field.nodes().size());
    for (size_t i = 0; i < theta.size(); ++i) {
      const Point2& x = field.nodes()[i];
      const double z = std::clamp((std::hypot(x.x - c.x, x.y - c.y) - r1) / (r2 - r1), 0.0, 1.0);
      const double chi = 1.0 - z * z * (3.0 - 2.0 * z);
      theta[i] = component == 0   ? Point2{chi, 0.0}
                 : component == 1 ? Point2{0.0, chi}
                                  : Point2{-chi * (x.y - b.c.y), chi * (x.x - b.c.x)};
    }
    const double d = field.shape_derivative(theta) * far.energy_scale_j_per_m() *
                     (component < 2 ? far.kappa_per_m() : 1.0 / b.half_length);
    EXPECT_LT(std::abs(d), 2e-3 * scale) << "component " << component;
  }
}

// Newton's third law for a tilted, offset pair: the forces on A and B are equal and opposite,
// and the moments balance about any point.
TEST(FinitePair, ForcesOnTheTwoPlateletsAreEqualAndOpposite) {
  const FinitePairProblem problem(nacl(1e-3), kMontmorillonite, {20e-9, 1e-9, 4e-9, 6e-9, 0.35});
  const auto field = problem.solve({});
  const PairForces a = field.forces(0, 0), b = field.forces(1, 0);
  const double scale = std::hypot(b.fx_n_per_m, b.fy_n_per_m);
  EXPECT_NEAR(a.fx_n_per_m + b.fx_n_per_m, 0.0, 1e-3 * scale);
  EXPECT_NEAR(a.fy_n_per_m + b.fy_n_per_m, 0.0, 1e-3 * scale);
  // About A's centre: tau_A + tau_B + (c_B - c_A) x F_B = 0.
  const double moment = a.torque_n + b.torque_n + 4e-9 * b.fy_n_per_m - 6e-9 * b.fx_n_per_m;
  EXPECT_NEAR(moment, 0.0, 1e-3 * scale * 10e-9);
  // And the 2D lateral force pushes B toward its closer end (the left one, turned
  // anticlockwise), the torque turns it back toward parallel.
  EXPECT_LT(b.torque_n, 0.0);
}

// Three platelets (C beside the pair, offset and turned): the forces on all three sum to zero,
// and so do their moments about A's centre (an isolated assembly: Newton's third law for the
// three, which the solve does not impose; each force is its own shape derivative). A third
// platelet stacked symmetrically above B leaves B in equilibrium.
TEST(FinitePair, ThreePlateletsForcesAndMomentsSumToZero) {
  const double len = 10e-9;
  const FinitePairProblem problem(nacl(1e-3), kMontmorillonite, {len, 1e-9, 0.0, 4e-9, 0.0},
                                  {{3e-9, 8e-9, 10.0 * M_PI / 180.0}});
  ASSERT_EQ(problem.rects().size(), 3u);
  const auto field = problem.solve({});
  const PairForces f[3] = {field.forces(0, 0), field.forces(1, 0), field.forces(2, 0)};
  const double centre[3][2] = {{0.0, 0.0}, {0.0, 4e-9}, {3e-9, 8e-9}};
  double scale = 0.0, fx = 0.0, fy = 0.0, moment = 0.0;
  for (int k = 0; k < 3; ++k) {
    scale = std::max(scale, std::hypot(f[k].fx_n_per_m, f[k].fy_n_per_m));
    fx += f[k].fx_n_per_m;
    fy += f[k].fy_n_per_m;
    moment += f[k].torque_n + centre[k][0] * f[k].fy_n_per_m - centre[k][1] * f[k].fx_n_per_m;
  }
  // Each platelet is pushed: none of the three is in equilibrium.
  for (int k = 0; k < 3; ++k) EXPECT_GT(std::hypot(f[k].fx_n_per_m, f[k].fy_n_per_m), 0.02 * scale);
  EXPECT_NEAR(fx, 0.0, 1e-3 * scale);
  EXPECT_NEAR(fy, 0.0, 1e-3 * scale);
  EXPECT_NEAR(moment, 0.0, 1e-3 * scale * len);

  const FinitePairProblem stack(nacl(1e-3), kMontmorillonite, {len, 1e-9, 0.0, 4e-9, 0.0},
                                {{0.0, 8e-9, 0.0}});
  PairSolveOptions coarse;
  coarse.tolerance = 0.02;
  const auto s = solve_pair(stack, coarse);
  ASSERT_EQ(s.on.size(), 3u);
  EXPECT_LT(std::hypot(s.on[1].fx_n_per_m, s.on[1].fy_n_per_m), 1e-3 * std::abs(s.on[0].fy_n_per_m));
  EXPECT_NEAR(s.on[2].fy_n_per_m, -s.on[0].fy_n_per_m, 1e-3 * std::abs(s.on[0].fy_n_per_m));
}

// The force is the derivative of the discrete free energy: the nodes moved by +-eps theta and
// the problem solved again, (J+ - J-) / 2 eps equals the shape derivative.
TEST(FinitePair, ForceIsTheDerivativeOfTheDiscreteFreeEnergy) {
  for (const Surface& s : {kMontmorillonite, Surface::potential(-0.08)}) {
    const FinitePairProblem problem(nacl(1e-3), s, {15e-9, 1e-9, 3e-9, 5e-9, 0.2});
    const auto field = problem.solve({});
    for (int component : {1, 2}) {
      const auto theta = field.motion_field(1, component, 0);
      const double analytic = field.shape_derivative(theta);
      const double eps = 1e-5;
      auto plus = field, minus = field;
      plus.move_nodes(theta, eps);
      minus.move_nodes(theta, -eps);
      const double fd = (plus.energy() - minus.energy()) / (2 * eps);
      EXPECT_NEAR(fd / analytic, 1.0, 1e-5) << s.describe() << ", component " << component;
    }
  }
}

// Refining every element size by sqrt 2, the free energy converges at second order (P1
// elements), and the force's steps shrink with it.
TEST(FinitePair, MeshRefinementConvergesAtSecondOrder) {
  const FinitePairProblem problem(nacl(1e-3), kMontmorillonite, {20e-9, 1e-9, 0.0, 5e-9, 0.0});
  std::vector<double> energy, force;
  for (int level = 0; level < 4; ++level) {
    PairMeshOptions mesh;
    mesh.refinement = std::pow(0.5, 0.5 * level);
    const auto field = problem.solve(mesh);
    energy.push_back(field.energy());
    force.push_back(field.forces(1, 0).fy_n_per_m);
  }
  for (int k = 0; k + 2 < 4; ++k) {
    const double order = 2.0 * std::log((energy[k] - energy[k + 1]) / (energy[k + 1] - energy[k + 2])) /
                         std::log(2.0);
    EXPECT_GT(order, 1.6) << k;
    EXPECT_LT(order, 2.6) << k;
  }
  EXPECT_LT(std::abs(force[3] - force[2]), std::abs(force[1] - force[0]));
  EXPECT_LT(std::abs(force[3] - force[2]), 0.01 * force[3]);
}

// Bad geometry is refused with the reason.
TEST(FinitePair, OverlappingOrShapelessPlateletsAreRefused) {
  const Fluid f = nacl(1e-3);
  EXPECT_THROW(FinitePairProblem p(f, kMontmorillonite, {20e-9, 1e-9, 0.0, 0.5e-9, 0.0}),
               claydem::InputError);
  EXPECT_THROW(FinitePairProblem p(f, kMontmorillonite, {20e-9, 1e-9, 0.0, 5e-9, 1.2}),
               claydem::InputError);  // crossed: no corner inside the other
  EXPECT_THROW(FinitePairProblem p(f, kMontmorillonite, {0.0, 1e-9, 0.0, 5e-9, 0.0}),
               claydem::InputError);
  EXPECT_THROW(FinitePairProblem p(f, kMontmorillonite, {20e-9, 1e-9, 0.0, 1.05e-9, 0.0}),
               claydem::InputError);  // a gap of 0.05 nm, below the smallest the 1D module takes
  // A third platelet on top of B, or too close to A.
  EXPECT_THROW(FinitePairProblem p(f, kMontmorillonite, {20e-9, 1e-9, 0.0, 5e-9, 0.0},
                                   {{2e-9, 5.5e-9, 0.0}}),
               claydem::InputError);
  EXPECT_THROW(FinitePairProblem p(f, kMontmorillonite, {20e-9, 1e-9, 0.0, 5e-9, 0.0},
                                   {{0.0, -1.05e-9, 0.0}}),
               claydem::InputError);
}
