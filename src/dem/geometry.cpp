#include "dem/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace claydem::dem {

double closest_arc_position(const Segment& a, const Vec2& p) {
  return std::clamp((p - a.center).dot(a.axis), -a.half_length_m, a.half_length_m);
}

ClosestPoints closest_points(const Segment& a, const Segment& b) {
  // Minimise |a.c + s u - b.c - t v|^2 over the box |s| <= ha, |t| <= hb (Ericson, Real-Time
  // Collision Detection 5.1.9, in centre form). u, v are unit, so the quadratic's diagonal is 1.
  const Vec2 r = a.center - b.center;
  const double c = a.axis.dot(b.axis);
  const double du = a.axis.dot(r), dv = b.axis.dot(r);
  const double denom = 1.0 - c * c;
  double s;
  if (denom > 1e-14) {
    s = std::clamp((c * dv - du) / denom, -a.half_length_m, a.half_length_m);
  } else {
    // Parallel: take the middle of the overlap of the projections (any s is optimal there).
    const double lo = std::max(-a.half_length_m, -du - b.half_length_m * std::abs(c));
    const double hi = std::min(a.half_length_m, -du + b.half_length_m * std::abs(c));
    s = lo <= hi ? 0.5 * (lo + hi) : std::clamp(-du, -a.half_length_m, a.half_length_m);
  }
  double t = std::clamp(c * s + dv, -b.half_length_m, b.half_length_m);
  // Re-clamp s for the clamped t: this is the exact minimiser of the convex box problem.
  s = std::clamp(c * t - du, -a.half_length_m, a.half_length_m);
  t = std::clamp(c * s + dv, -b.half_length_m, b.half_length_m);
  ClosestPoints out;
  out.s_a = s;
  out.s_b = t;
  out.point_a = a.point(s);
  out.point_b = b.point(t);
  out.distance_m = (out.point_a - out.point_b).norm();
  return out;
}

FacingRegion facing_region(const Segment& a, const Segment& b) {
  const double centre = (b.center - a.center).dot(a.axis);
  const double reach = b.half_length_m * std::abs(b.axis.dot(a.axis));
  return {std::max(-a.half_length_m, centre - reach), std::min(a.half_length_m, centre + reach)};
}

}  // namespace claydem::dem
