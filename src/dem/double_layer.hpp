#pragma once
// Double-layer repulsion between platelets (docs/dem.md, "Double layer"). Along each face of a
// platelet, at Gauss points, a ray along the face normal finds the nearest neighbouring
// platelet on that side; it shields the ones behind it (the double layers of a stack do not
// reach through a platelet). The local half-gap h = (lambda - t)/2 follows from the distance
// lambda along the ray, and the sample's energy is w W V(h), with V(h) the integral of 2 Pi
// from h to the cutoff (the parallel-plate gap energy per unit area) and W a smooth window
// that fades the sample out at the hit platelet's ends and at steep inclinations. Forces and
// torques are the exact gradient of that energy, so the interaction conserves energy,
// momentum and angular momentum. Both platelets of a gap sample it, each with half weight: for
// parallel plates the two samplings are identical and sum to Pi times the facing length.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "dem/geometry.hpp"
#include "pb/pressure_law.hpp"

namespace claydem::dem {

class EndKernels;
class PairKernel;

// V(h) = integral from h to the cutoff of 2 Pi(h') dh' (J/m^2), from a pressure law: Gauss
// quadrature between log-spaced nodes, quintic Hermite between them (V' = -2 Pi and
// V'' = -2 dPi/dh at the nodes, from the law). Below the floor Pi is held at Pi(floor), so V
// grows linearly; beyond the cutoff V = 0.
class GapEnergy {
 public:
  GapEnergy(const pb::PressureLaw& law, double floor_half_gap_m, double cutoff_half_gap_m,
            int nodes = 400);
  double operator()(double half_gap_m) const;
  // V, U, Pi = -V'/2 and dPi/dh = -V''/2 of the interpolant at once (one table lookup).
  // U(h) = integral from h to the cutoff of V (J/m): the exact integral of the interpolant (so
  // dU/dh = -V to rounding), from the linear V below the floor, 0 beyond the cutoff. Below the
  // floor Pi is held (dPi/dh = 0). The double layer's forces take Pi from here, not from the
  // law (except for a law that solves at every call), so they are the exact gradient of its
  // energy; Pi is within 2e-8 of the law's (test TableMatchesTheLawAndItsIntegrals).
  struct Point {
    double v = 0.0, u = 0.0, pressure_pa = 0.0, dpressure_dh_pa_per_m = 0.0;
  };
  Point at(double half_gap_m) const;
  // The interpolant about h_m on the interval [lo_m, hi_m] that holds h_m, where it is one
  // polynomial (the linear V below the floor, zero beyond the cutoff): its Taylor coefficients
  // c_i = V^(i)(h_m) / i!, i = 0..5. So V, Pi and their integrals along a stretch of gaps
  // inside the interval follow exactly from one lookup.
  struct Local {
    double lo_m = 0.0, hi_m = 0.0, h_m = 0.0;
    double c[6] = {};
    bool holds(double half_gap_m) const { return half_gap_m >= lo_m && half_gap_m <= hi_m; }
    Point at(double half_gap_m) const {  // u is left 0
      const double x = half_gap_m - h_m;
      const double v = c[0] + x * (c[1] + x * (c[2] + x * (c[3] + x * (c[4] + x * c[5]))));
      const double v1 = c[1] + x * (2 * c[2] + x * (3 * c[3] + x * (4 * c[4] + x * 5 * c[5])));
      const double v2 = 2 * c[2] + x * (6 * c[3] + x * (12 * c[4] + x * 20 * c[5]));
      return {v, 0.0, -0.5 * v1, -0.5 * v2};
    }
  };
  Local local(double half_gap_m) const;
  // local(h_m) into `out` where it holds at both h_a and h_b (true); false where it does not,
  // having computed no more than the interval (a piece whose gaps leave it takes another rule).
  bool local_over(double h_m, double h_a, double h_b, Local& out) const;
  double cutoff_half_gap_m() const { return cutoff_m_; }
  double floor_half_gap_m() const { return floor_m_; }

 private:
  int interval(double h) const;
  Local expand(int k, double h) const;  // about h in interval k
  static constexpr int kBucketBits = 7;
  // Interval k, [h_k, h_k+1]: V = sum a_i t^i (i = 0..5) with t = (h - h_k) / dh, and
  // U(h) = u0 - dh sum a_i t^(i+1) / (i+1).
  struct Segment {
    double h0, inv_dh, dh, u0, a[6];
  };
  double floor_m_, cutoff_m_;
  double floor_v_ = 0.0, floor_dv_ = 0.0, floor_u_ = 0.0;  // V, V' and U at the floor
  std::vector<double> h_;                                  // the nodes
  std::vector<Segment> segments_;
  std::uint64_t first_bucket_ = 0;
  std::vector<int> bucket_start_;  // the interval at the lower edge of each bucket
};

struct DoubleLayer {
  std::shared_ptr<const pb::PressureLaw> law;
  double cutoff_half_gap_m = 0.0;  // no pressure beyond this half-gap
  double floor_half_gap_m = 0.0;   // below this the pressure is held at Pi(floor)
  int panels = 8;                  // per platelet face; 4 Gauss-Legendre points each
  // pieces: the facing region split where the integrand is not smooth, each smooth piece
  // integrated exactly from V and U (Gauss where a window varies); panels: the fixed panels
  // above (docs/numerics.md, "Quadrature error").
  enum class Quadrature { pieces, panels };
  Quadrature quadrature = Quadrature::panels;
  // Fade-out of a sample near the hit platelet's end (over this length along its axis;
  // see end_taper_m) and between these |cos| of the inclination (fully on above the upper).
  double end_taper_m = 0.0;  // 0: half the thickness
  double inclination_cos_off = 0.25, inclination_cos_on = 0.5;
  std::shared_ptr<const GapEnergy> energy;  // built by World::set_double_layer
  // The pair model. local_gap: the gap energy V(h) at each sample's local gap, as above.
  // kernel: the pair kernel (dem/pair_kernel.hpp) between the sample's point and the whole
  // facing face of each platelet its ray meets, found as for local_gap (nearest first, each
  // shielding those behind it), but met within kernel_fringe_m beyond its ends too (fully over
  // the first half); plus,
  // where end_kernel is given, the end terms of the face ends (docs/dem.md, "Pair kernel").
  // With it, pieces is the kernel's own moving graded rule (dem/double_layer_kernel.cpp).
  enum class Pair { local_gap, kernel };
  Pair pair = Pair::local_gap;
  double kernel_fringe_m = 0.0;  // 0: the kernel's range
  // The face kernel's obliquity exponent m (dem/pair_kernel.hpp): a point sees a face at
  // distance D through D^m times the line integral of the kernel k_m. 0.5 scored best on the
  // 2D PB map of isolated pairs (docs/validation.md, "Other pair energies").
  double kernel_obliquity_exponent = 0.5;
  // With quadrature = pieces: Gauss points per piece of the kernel's graded moving rule
  // (dem/double_layer_kernel.cpp).
  int kernel_piece_points = 8;
  bool kernel_pieces() const { return pair == Pair::kernel && quadrature == Quadrature::pieces; }
  // The points a piece of the reference that the kernel's pieces rule is measured against:
  // itself at 4 times its points, at least 32 (a panel rule misses its cuts' forces).
  int kernel_reference_points() const { return std::max(32, 4 * kernel_piece_points); }
  std::shared_ptr<const PairKernel> kernel;      // built by DoubleLayerField from energy
  std::shared_ptr<const EndKernels> end_kernel;  // optional: the end terms' kernels, or
  // built (by DoubleLayerField) from these nodes: rho(D) / Pi(D / 2) at separations D, one
  // row of ratios per calibration length (dem/double_layer_pair.hpp, KernelEnds)
  std::vector<double> end_separation_m, end_length_m;
  std::vector<std::vector<double>> end_ratio_m;
  // Largest segment distance at which it acts: t + 2 cutoff.
  double range_m(double thickness_m) const { return thickness_m + 2.0 * cutoff_half_gap_m; }
};

// Quintic smoothstep on [0, 1] (0 below, 1 above) and its derivative.
inline double smoothstep(double z) {
  if (z <= 0.0) return 0.0;
  if (z >= 1.0) return 1.0;
  return z * z * z * (10.0 - 15.0 * z + 6.0 * z * z);
}
inline double smoothstep_slope(double z) {
  if (z <= 0.0 || z >= 1.0) return 0.0;
  return 30.0 * z * z * (1.0 - z) * (1.0 - z);
}

}  // namespace claydem::dem
