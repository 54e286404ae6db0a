#pragma once
// A pair kernel for the double layer between finite platelets (docs/validation.md, "A pair
// kernel with end terms"). The energy of two facing faces A and B is
//
//     E = int_A int_B k(|a - b|) ds_a ds_b,
//
// with k the Abel inversion of a pressure law Pi(D) of the separation D between the faces,
//
//     k(r) = (1/pi) int_0^inf Pi(r cosh u) du,
//
// so that the line integral over an infinite plate at separation D is the parallel-plate gap
// energy, int k(sqrt(D^2 + s^2)) ds = W(D) = int_D^inf Pi(D') dD', at every D. The same
// construction turns the stacked pairs' end correction into the kernel of the end terms.
//
// With an obliquity exponent m > 0 (of_gap_energy), a point a sees the other face B through
//
//     K(a; B) = D^m int_B k_m(|a - b|) ds_b,   D the distance from a to B's line,
//
// that is, each pair of points weighs k_m(r) r^m cos^m(psi), psi the angle between a - b and
// B's normal: the field of a face reaches a point the less the more obliquely it faces it. k_m is
// the Abel inversion of -d/dD (W(D) / D^m), so that an infinite plate still has W(D) at every
// D. The two faces' samplings at half weight make the pair energy symmetric in A and B.
//
// The kernel is tabulated (k and dk/dr at log-spaced nodes, cubic Hermite between them), and
// the line integral over a straight face is a fixed Gauss rule in u (t = D sinh u) whose
// derivatives are those of the rule itself, so forces built from it are the exact gradient of
// the discrete energy.
#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include "pb/pressure_law.hpp"

namespace claydem::dem {

class GapEnergy;

class PairKernel {
 public:
  // pressure(D): the law and its slope at the separation D (m); zero beyond range_m, the
  // largest separation at which it acts. Below min_separation_m k is held at its value there.
  PairKernel(const std::function<pb::PressureSample(double)>& pressure, double min_separation_m,
             double range_m, int nodes = 600);
  // The DEM's own law: Pi(D) = Pi(h = D / 2) of the gap-energy table, which acts to its
  // cutoff (D = 2 h_c) and holds Pi below its floor.
  // With obliquity_exponent m > 0, the kernel k_m of the face line face_line (above).
  static PairKernel of_gap_energy(const GapEnergy& gap, double obliquity_exponent = 0.0,
                                  int nodes = 600);

  struct Value {
    double k = 0.0, dk_dr = 0.0;  // Pa, Pa/m
  };
  Value at(double r_m) const;
  double range_m() const { return range_m_; }

  // The end terms' kernel: the Abel inversion of rho(D) = r(D) Pi(D / 2), Pi from the gap
  // table (to its cutoff), with r interpolated linearly in ln D between the nodes (separations
  // in m) and held beyond them.
  static std::shared_ptr<const PairKernel> end_terms(const std::vector<double>& separation_m,
                                                     const std::vector<double>& ratio_m,
                                                     const GapEnergy& gap);

  // int_{tau1}^{tau2} k(sqrt(D^2 + t^2)) dt (J/m^2) over a straight segment at distance D from
  // the point, tau along it from the foot of the perpendicular, and its partial derivatives.
  struct Line {
    double value = 0.0, d_distance = 0.0, d_tau1 = 0.0, d_tau2 = 0.0;
  };
  // From a table of G(D, tau) = int_0^tau k(sqrt(D^2 + t^2)) dt, bicubic Hermite in
  // x = ln D + 40 D / range and z = asinh(tau / D) / acosh(range / D), so line = G(D, tau2) - G(D,
  // tau1) costs two lookups; the derivatives are the interpolant's own.
  Line line(double distance_m, double tau1_m, double tau2_m) const;
  // The same by the 72-point rule in u that builds the table (and checks it).
  Line line_by_rule(double distance_m, double tau1_m, double tau2_m) const;
  // What a face sees: D^m line(D, tau1, tau2) with the kernel's obliquity exponent m (line
  // itself where m = 0); below the smallest separation D is held, as the line is.
  Line face_line(double distance_m, double tau1_m, double tau2_m) const;
  double obliquity_exponent() const { return obliquity_exponent_; }

 private:
  double min_r_m_, range_m_, log_min_, inv_step_;
  double obliquity_exponent_ = 0.0;
  std::vector<double> r_, k_, dk_;  // nodes, k and dk/dr there
  // G at (ln D_i, z_j): value, d/dlnD, d/dz, d2/dlnD dz; rows of kZNodes.
  struct Node {
    double g, gx, gz, gxz;
  };
  static constexpr int kDNodes = 512, kZNodes = 64;
  double g_scale_m_ = 0.0, g_x0_ = 0.0, g_step_x_ = 0.0;
  double x_of(double d) const { return std::log(d) + d / g_scale_m_; }
  std::vector<Node> g_;
  struct Half {
    double value, d_distance, d_tau;
  };
  struct Row {  // what both ends of a line share: D, U = acosh(range / D), dU/dD, x(D) in steps
    double d, big_u, du_big_dd, x;
  };
  Half half_line(const Row& row, double tau) const;  // G(D, tau), tau >= 0, D in the table
};

// The end terms' kernels, calibrated on stacked pairs of one or more lengths (ascending). A
// pair of mean length L takes the two whose lengths bracket L, weighted linearly in 1 / L,
// and the nearest one beyond them; with one kernel every pair takes it. The weight depends on
// the platelets' lengths alone, which do not move, so forces stay the energy's gradient.
class EndKernels {
 public:
  explicit EndKernels(std::shared_ptr<const PairKernel> kernel) : EndKernels({0.0}, {kernel}) {}
  EndKernels(std::vector<double> length_m, std::vector<std::shared_ptr<const PairKernel>> kernels);
  // PairKernel::end_terms of each row of ratios (one per length) at the same nodes.
  static std::shared_ptr<const EndKernels> of_nodes(const std::vector<double>& separation_m,
                                                    const std::vector<double>& length_m,
                                                    const std::vector<std::vector<double>>& ratio_m,
                                                    const GapEnergy& gap);
  // face_line of the kernels for a pair of mean length pair_length_m.
  PairKernel::Line face_line(double distance_m, double tau1_m, double tau2_m,
                             double pair_length_m) const;

 private:
  std::vector<double> length_m_;
  std::vector<std::shared_ptr<const PairKernel>> kernels_;
};

}  // namespace claydem::dem
