#pragma once
// Geometry kernels for 2D platelets: small pure functions on plain structs (docs/dem.md,
// section "Geometry"). A platelet's mid-surface is a segment: centre, unit axis, half-length.
#include <Eigen/Core>

namespace claydem::dem {

using Vec2 = Eigen::Vector2d;

inline double cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}
// omega x r for an out-of-plane angular velocity omega.
inline Vec2 cross(double omega, const Vec2& r) {
  return {-omega * r.y(), omega * r.x()};
}
inline Vec2 axis_of(double angle_rad) {
  return {std::cos(angle_rad), std::sin(angle_rad)};
}

struct Segment {
  Vec2 center;
  Vec2 axis;  // unit
  double half_length_m = 0.0;
  Vec2 point(double s) const { return center + s * axis; }  // s in [-half, half]
};

struct ClosestPoints {
  double s_a = 0.0, s_b = 0.0;  // arc positions from each centre
  Vec2 point_a, point_b;
  double distance_m = 0.0;
};

// Closest points of two segments. Robust for parallel, collinear, crossing and touching
// segments (for parallel ones any closest pair may be returned: the distance is unique).
ClosestPoints closest_points(const Segment& a, const Segment& b);

// Closest point of segment a to point p: the arc position, clamped.
double closest_arc_position(const Segment& a, const Vec2& p);

// The facing region: the part of a's axis covered by the projection of b onto it,
// [s_min, s_max] in a's arc position. Empty (s_min > s_max) when the projections do not overlap.
struct FacingRegion {
  double s_min = 0.0, s_max = -1.0;
  bool empty() const { return s_min > s_max; }
  double length_m() const { return empty() ? 0.0 : s_max - s_min; }
};
FacingRegion facing_region(const Segment& a, const Segment& b);

// The periodic image of a separation closest to zero in a width x height cell.
// One periodic coordinate into [-w/2, w/2]. Positions live in the cell, so differences are
// within one period and a compare-and-shift does (no rounding call in the hot loops).
inline double nearest_image(double d, double w) {
  if (d > 0.5 * w) {
    d -= w;
    if (d > 0.5 * w) d -= w * std::nearbyint(d / w);
  } else if (d < -0.5 * w) {
    d += w;
    if (d < -0.5 * w) d -= w * std::nearbyint(d / w);
  }
  return d;
}

inline Vec2 minimum_image(Vec2 d, double width_m, double height_m) {
  return {nearest_image(d.x(), width_m), nearest_image(d.y(), height_m)};
}

}  // namespace claydem::dem
