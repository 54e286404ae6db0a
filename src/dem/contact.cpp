#include "dem/contact.hpp"

#include <algorithm>
#include <cmath>

namespace claydem::dem {
namespace {

// One contact point: point_a on a's mid-line, point_b on b's, closer than t.
void point_force(const ContactLaw& law, double t, double dt, const PairState& s, const Vec2& pa,
                 const Vec2& pb, Vec2& spring, PairForce& out) {
  Vec2 n = pa - pb;
  const double d = n.norm();
  // Crossing mid-lines (d = 0): push along a's normal, away from b's centre.
  if (d > 1e-12 * t) {
    n /= d;
  } else {
    n = Vec2(-s.a.axis.y(), s.a.axis.x());
    if (n.dot(s.a.center - s.b.center) < 0.0) n = -n;
  }
  const double overlap = t - d;
  const Vec2 point = 0.5 * (pa + pb);
  const Vec2 v_rel = (s.velocity_a + cross(s.omega_a, point - s.a.center)) -
                     (s.velocity_b + cross(s.omega_b, point - s.b.center));
  const double vn = v_rel.dot(n);
  const double m_eff = s.mass_a * s.mass_b / (s.mass_a + s.mass_b);
  const double damping = 2.0 * law.damping_ratio * std::sqrt(law.normal_stiffness_pa * m_eff);
  const double fn = std::max(0.0, law.normal_stiffness_pa * overlap - damping * vn);
  // Cundall-Strack: accumulate the tangential displacement, keep it in the tangent plane, cap
  // it at the Coulomb limit (slip).
  const Vec2 vt = v_rel - vn * n;
  spring += vt * dt;
  spring -= spring.dot(n) * n;
  Vec2 ft = -law.tangential_stiffness_pa * spring;
  const double limit = law.friction * fn;
  const double ft_norm = ft.norm();
  if (ft_norm > limit) {
    ft *= limit / ft_norm;
    spring = -ft / law.tangential_stiffness_pa;
  }
  out.add(fn * n + ft, point, s);
  out.normal_force_n_per_m += fn;
  out.max_overlap_m = std::max(out.max_overlap_m, overlap);
  ++out.contact_points;
}

}  // namespace

void contact_force(const ContactLaw& law, double t, double dt, const PairState& s,
                   ContactHistory& h, PairForce& out) {
  // Most listed pairs are there for the double layer's longer reach: centres farther apart
  // than the half-lengths plus t cannot touch (the exact test below would say the same).
  const double reach = s.a.half_length_m + s.b.half_length_m + t;
  if ((s.b.center - s.a.center).squaredNorm() >= reach * reach) {
    h = ContactHistory{};
    return;
  }
  const double sine = std::abs(cross(s.a.axis, s.b.axis));
  bool touched[2] = {false, false};
  const FacingRegion face = facing_region(s.a, s.b);
  const double parallel = (h.two_points ? 2.0 : 1.0) * law.parallel_sine;
  h.two_points = sine < parallel && !face.empty() && face.length_m() > 1e-9 * t;
  std::array<ContactPoint, 2> points;
  const int n = contact_points(s.a, s.b, t, h.two_points != 0, face, points);
  for (int k = 0; k < n; ++k) {
    const ContactPoint& p = points[k];
    if (!p.touching) continue;
    if (!h.active[p.slot]) h.spring_m[p.slot].setZero();
    point_force(law, t, dt, s, p.on_a, p.on_b, h.spring_m[p.slot], out);
    touched[p.slot] = true;
  }
  for (int k = 0; k < 2; ++k) {
    h.active[k] = touched[k];
    if (!touched[k]) h.spring_m[k].setZero();
  }
  if (!touched[0] && !touched[1]) h.two_points = 0;  // apart: the next touch chooses afresh
}

int contact_points(const Segment& a, const Segment& b, double t, bool two_points,
                   const FacingRegion& face, std::array<ContactPoint, 2>& points) {
  if (two_points) {
    for (int k = 0; k < 2; ++k) {
      const Vec2 pa = a.point(k == 0 ? face.s_min : face.s_max);
      const Vec2 pb = b.point(closest_arc_position(b, pa));
      points[k] = {pa, pb, k, (pa - pb).squaredNorm() < t * t};
    }
    return 2;
  }
  const ClosestPoints c = closest_points(a, b);
  points[0] = {c.point_a, c.point_b, 0, c.distance_m < t};
  return 1;
}

double stable_time_step_s(double stiffness, double coupling, double damping_ratio,
                          double factor) {
  const double omega = std::sqrt(12.0 * stiffness * coupling);
  const double z = damping_ratio;
  return factor * 2.0 * (std::sqrt(1.0 + z * z) - z) / omega;
}

double contact_time_step_s(const ContactLaw& law, double m, double inertia, double max_length,
                           double safety) {
  // One contact point at a platelet end couples translation and rotation with stiffness
  // k (1/m + (L/2)^2 / I) (= 4 k / m for a rod). A platelet squeezed face to face between two
  // others carries 4 points, and the staggered mode of a stack (neighbours moving opposite)
  // doubles the frequency again: omega_max^2 = 12 k (1/m + (L/2)^2 / I) covers it.
  const double k = std::max(law.normal_stiffness_pa, law.tangential_stiffness_pa);
  return stable_time_step_s(k, 1.0 / m + 0.25 * max_length * max_length / inertia,
                            law.damping_ratio, safety);
}
}  // namespace claydem::dem
