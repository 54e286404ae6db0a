#include "dem/oedometer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/error.hpp"

namespace claydem::dem {

void orientation_fabric(const Platelets& p, double& order, double& angle) {
  double c = 0.0, s = 0.0;
  for (double a : p.angle_rad) {
    c += std::cos(2.0 * a);
    s += std::sin(2.0 * a);
  }
  c /= static_cast<double>(p.size());
  s /= static_cast<double>(p.size());
  order = std::hypot(c, s);
  angle = 0.5 * std::atan2(s, c);
}

namespace {
double mean_length(const Platelets& p) {
  double sum = 0.0;
  for (double l : p.length_m) sum += l;
  return sum / static_cast<double>(p.size());
}
}  // namespace

double cut_half_gap_m(const pb::PressureLaw& law, double floor_half_gap_m, double pressure_pa) {
  const double lo = floor_half_gap_m, hi = 1e-5;
  // With van der Waals the pressure changes sign: cut where |Pi| falls to it for good.
  if (dynamic_cast<const pb::WithVanDerWaals*>(&law)) {
    return pb::outermost_half_gap(law, pressure_pa, lo, hi, true, 1e-6);
  }
  if (law.pressure_pa(hi) >= pressure_pa) return hi;
  if (law.pressure_pa(lo) <= pressure_pa) return lo;
  return pb::half_gap_for_pressure(law, pressure_pa, lo, hi, 1e-6);
}

double attraction_contact_stiffness_pa(const DoubleLayer& ddl, double max_length_m,
                                       double thickness_m) {
  if (!dynamic_cast<const pb::WithVanDerWaals*>(ddl.law.get())) return 0.0;
  // The law on a log grid from the floor (where it is held below) to the cutoff, 64 points per
  // octave: the pull is deepest at the floor or at a smooth minimum the grid resolves.
  double p_min = 0.0;
  const double ratio = std::exp2(1.0 / 64.0);
  for (double h = ddl.floor_half_gap_m; h <= ddl.cutoff_half_gap_m; h *= ratio) {
    p_min = std::min(p_min, ddl.law->pressure_pa(h));
  }
  return 5.0 * -p_min * max_length_m / thickness_m;
}

StageRecord run_stage(World& w, int index, double target, const StageControl& c,
                      const StageMonitor& monitor, const StageResume& resume) {
  if (!(target > 0.0)) throw InputError("stage stress must be positive");
  StageRecord r;
  r.stage = index;
  r.target_pa = target;
  // A stage resumed mid-way: the state is a checkpoint's, taken with this stage's settings, so
  // they are set again without touching its forces, and the servo keeps its integral.
  const bool fresh = resume.steps == 0;
  const double l_mean = mean_length(w.platelets());
  // Under FIRE the holds weigh their estimated errors against the force this stage is judged
  // by (docs/numerics.md, "Holds under FIRE"); set before the refresh below evaluates them.
  w.set_stage_force_tolerance(c.max_unbalanced_force_ratio * target * l_mean);
  if (const DoubleLayer* ddl = w.double_layer()) {
    // Cut the double layer where it no longer matters at this stage's stress.
    DoubleLayer cut = *ddl;
    const auto& law = *cut.law;
    cut.cutoff_half_gap_m =
        cut_half_gap_m(*cut.law, cut.floor_half_gap_m, c.cutoff_pressure_fraction * target);
    r.cutoff_half_gap_m = cut.cutoff_half_gap_m;
    r.cutoff_pressure_pa = law.pressure_pa(cut.cutoff_half_gap_m);
    w.set_double_layer(cut, fresh);
  }
  // With attraction the contacts must also hold the law's deepest pull (0 without).
  const double kn_attraction =
      w.double_layer()
          ? attraction_contact_stiffness_pa(
                *w.double_layer(),
                *std::max_element(w.platelets().length_m.begin(), w.platelets().length_m.end()),
                w.thickness_m())
          : 0.0;
  if (c.contact_stiffness_to_stress > 0.0 || kn_attraction > w.contact_law().normal_stiffness_pa) {
    ContactLaw law = w.contact_law();
    const double ratio = c.contact_tangential_to_normal > 0.0
                             ? c.contact_tangential_to_normal
                             : law.tangential_stiffness_pa / law.normal_stiffness_pa;
    law.normal_stiffness_pa =
        std::max(c.contact_stiffness_to_stress > 0.0 ? c.contact_stiffness_to_stress * target
                                                     : law.normal_stiffness_pa,
                 kn_attraction);
    law.tangential_stiffness_pa = ratio * law.normal_stiffness_pa;
    w.set_contact_law(law, fresh);
  }
  if (fresh) w.reset_fire();  // FIRE starts each stage from rest
  w.set_height_control(HeightControl::stress_servo);
  auto& servo = w.servo();
  servo.target_sigma_yy_pa = target;
  if (fresh) servo.integral_error_s = 0.0;
  servo.max_strain_rate_per_s =
      c.inertial_number * std::sqrt(target / c.solid_density_kg_per_m3) / l_mean;
  servo.proportional_per_s = servo.max_strain_rate_per_s / c.servo_band;
  long steps = resume.steps;
  const long evaluations0 = w.double_layer_evaluations() - resume.double_layer_evaluations;
  const bool balance = c.criterion == StageControl::Criterion::balance;
  r.window_start_step = fresh ? 0 : resume.window_start_step;
  r.window_start_void_ratio = fresh ? w.void_ratio() : resume.window_start_void_ratio;
  r.void_ratio_drift = fresh ? std::numeric_limits<double>::quiet_NaN() : resume.void_ratio_drift;
  const double l_mean2 = l_mean * l_mean;
  // A stage resumed at or past its budget (a restart that lowered it) still gets one check,
  // with no step, so that its record holds the ratios of where it stands.
  for (bool checked = false; steps < c.max_steps || !checked; checked = true) {
    // Checks every check_every steps, and at the budget (which is then spent, not overshot).
    const long chunk = std::max(0L, std::min(c.check_every, c.max_steps - steps));
    w.run(chunk);
    steps += chunk;
    w.refresh_double_layer();  // with multiple time steps, judge the stage on fresh forces
    const Platelets& p = w.platelets();
    const double count = static_cast<double>(p.size());
    double unbalanced = 0.0, largest = 0.0, torque = 0.0;
    for (size_t i = 0; i < p.size(); ++i) {
      const double f = p.force_n_per_m[i].norm();
      unbalanced += f;
      largest = std::max(largest, f);
      torque += std::abs(p.torque_n[i]);
    }
    r.unbalanced_force_ratio = unbalanced / count / (target * l_mean);
    r.max_force_ratio = largest / (target * l_mean);
    r.unbalanced_torque_ratio = torque / count / (target * l_mean2);
    r.kinetic_energy_ratio = p.kinetic_energy_j_per_m() / (target * w.cell().area_m2());
    // The drift window: tumbling, so that a stage is judged at its ends only.
    bool window_end = false;
    if (steps - r.window_start_step >= c.drift_window) {
      const double e = w.void_ratio();
      r.void_ratio_drift = std::abs(e - r.window_start_void_ratio) / e;
      r.window_start_step = steps;
      r.window_start_void_ratio = e;
      window_end = true;
    }
    const bool on_target = steps >= c.min_steps &&
                           std::abs(w.stress().yy / target - 1.0) < c.servo_tolerance &&
                           r.unbalanced_force_ratio < c.max_unbalanced_force_ratio;
    const bool settled =
        balance ? window_end && r.unbalanced_torque_ratio < c.max_unbalanced_force_ratio &&
                      r.max_force_ratio < 10.0 * c.max_unbalanced_force_ratio &&
                      r.void_ratio_drift < c.max_void_ratio_drift
                : r.kinetic_energy_ratio < c.max_kinetic_energy_ratio;
    if (on_target && settled) {
      r.converged = true;
      break;
    }
    // The monitor (which may checkpoint or interrupt the stage) only while steps are left: a
    // stage resumed at its budget would end with no check, and its record without the ratios
    // above (a SIGTERM in a stage's last check left such a row in stages.csv).
    if (monitor && steps < c.max_steps) {
      r.steps = steps;  // with the ratios above: the stage so far
      r.double_layer_evaluations = w.double_layer_evaluations() - evaluations0;
      r.sigma_v_pa = w.stress().yy;
      r.void_ratio = w.void_ratio();
      if (monitor(w, r)) {
        r.interrupted = true;
        break;
      }
    }
  }
  r.steps = steps;
  r.double_layer_evaluations = w.double_layer_evaluations() - evaluations0;
  r.sigma_v_pa = w.stress().yy;
  r.sigma_h_pa = w.stress().xx;
  r.void_ratio = w.void_ratio();
  r.coordination = w.coordination();
  orientation_fabric(w.platelets(), r.order_parameter, r.principal_angle_rad);
  r.contact_share = w.stress().yy != 0.0 ? w.contact_sigma_yy_pa() / w.stress().yy : 0.0;
  r.face_gaps_m = face_gaps_m(w.platelets(), w.cell(), w.thickness_m(), w.neighbors().pairs);
  if (const DoubleLayer* ddl = w.double_layer()) {
    // Once per stage: the same forces with many more panels (changes nothing in the world).
    r.quadrature_reference_panels = c.quadrature_reference_panels > 0
                                         ? c.quadrature_reference_panels
                                         : quadrature_reference_panels(*ddl);
    const auto q = scaled_quadrature_error(w, r.quadrature_reference_panels, target);
    r.quadrature_stress_error = q.stress;
    r.quadrature_force_error = q.force;
    r.quadrature_torque_error = q.torque;
    // And what the cutoff dropped: the same state cut where Pi is ten times smaller.
    const CutoffCost cost =
        cutoff_stress_error(w, 0.1 * c.cutoff_pressure_fraction * target, target);
    r.cutoff_stress_error = cost.stress_error;
    r.cutoff_reference_pressure_pa = cost.reference_pressure_pa;
  }
  return r;
}

CutoffCost cutoff_stress_error(const World& w, double wider_pressure_pa, double sigma_pa) {
  const DoubleLayer* ddl = w.double_layer();
  if (!ddl) return {};
  // The widest cutoff the cell allows: the list's reach (projected length, t + 2 h and the
  // skin; NeighborList::build) below half the cell in each direction, with a margin.
  const Vec2 extent_m = w.platelets().max_projected_length_m();
  const double skin_m = w.numerics().double_layer_skin_fraction * w.thickness_m();
  const double range_max_m = 0.999 * std::min(0.5 * w.cell().width_m - extent_m.x(),
                                              0.5 * w.cell().height_m - extent_m.y()) -
                             skin_m;
  DoubleLayer wider = *ddl;
  wider.cutoff_half_gap_m =
      std::min(cut_half_gap_m(*wider.law, wider.floor_half_gap_m, wider_pressure_pa),
               0.5 * (range_max_m - w.thickness_m()));
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (!(wider.cutoff_half_gap_m > ddl->cutoff_half_gap_m)) return {kNaN, kNaN};
  World copy = w;
  copy.refresh_forces();  // every source afresh (w's may be held)
  const double base_pa = copy.double_layer_sigma_yy_pa();
  try {
    copy.set_double_layer(wider);  // rebuilds the neighbour list for the wider reach
  } catch (const InputError&) {
    return {kNaN, kNaN};  // (the margin above should leave no such case)
  }
  return {(copy.double_layer_sigma_yy_pa() - base_pa) / sigma_pa,
          wider.law->pressure_pa(wider.cutoff_half_gap_m)};
}

std::vector<double> face_gaps_m(const Platelets& p, const PeriodicCell& cell, double thickness_m,
                                const std::vector<NeighborPair>& pairs, double max_sin, int rays) {
  // Each platelet's listed neighbours (compressed rows), to find what lies between a pair.
  const size_t n = p.size();
  std::vector<std::uint32_t> offset(n + 1, 0), adjacent(2 * pairs.size());
  for (const auto& pr : pairs) {
    ++offset[pr.i + 1];
    ++offset[pr.j + 1];
  }
  for (size_t i = 0; i < n; ++i) offset[i + 1] += offset[i];
  std::vector<std::uint32_t> fill(offset.begin(), offset.end() - 1);
  for (const auto& pr : pairs) {
    adjacent[fill[pr.i]++] = pr.j;
    adjacent[fill[pr.j]++] = pr.i;
  }
  std::vector<double> gaps;
  for (const auto& pr : pairs) {
    const Segment a = p.segment(pr.i);
    Segment b = p.segment(pr.j);
    b.center = a.center + minimum_image(b.center - a.center, cell.width_m, cell.height_m);
    if (std::abs(cross(a.axis, b.axis)) > max_sin) continue;
    const FacingRegion facing = facing_region(a, b);
    if (facing.empty()) continue;
    const Vec2 na(-a.axis.y(), a.axis.x()), nb(-b.axis.y(), b.axis.x());
    const Vec2 m = (b.center - a.center).dot(na) >= 0.0 ? na : Vec2(-na);  // toward b
    // Where the ray from x along m meets segment s's axis: lambda, or infinity if it misses.
    auto hit = [&](const Vec2& x, const Segment& s) {
      const double det = cross(m, s.axis);
      if (std::abs(det) < 1e-12) return std::numeric_limits<double>::infinity();
      const Vec2 r = s.center - x;
      const double lambda = cross(r, s.axis) / det, mu = cross(r, m) / det;
      return lambda > 0.0 && std::abs(mu) <= s.half_length_m
                 ? lambda
                 : std::numeric_limits<double>::infinity();
    };
    int seen = 0;
    for (int k = 0; k < rays; ++k) {
      const Vec2 x = a.point(facing.s_min + (k + 0.5) / rays * facing.length_m());
      const double to_b = hit(x, b);
      bool first = std::isfinite(to_b);
      for (std::uint32_t e = offset[pr.i]; first && e < offset[pr.i + 1]; ++e) {
        if (adjacent[e] == pr.j) continue;
        Segment c = p.segment(adjacent[e]);
        c.center = a.center + minimum_image(c.center - a.center, cell.width_m, cell.height_m);
        first = !(hit(x, c) < to_b);
      }
      seen += first ? 1 : 0;
    }
    if (2 * seen < rays) continue;  // mostly behind other platelets: not a face neighbour
    const Vec2 middle = a.point(0.5 * (facing.s_min + facing.s_max));
    gaps.push_back(std::abs((middle - b.center).dot(nb)) - thickness_m);
  }
  return gaps;
}

ScaledQuadratureError scaled_quadrature_error(const World& w, int reference_panels,
                                              double sigma_pa) {
  const auto q = w.double_layer_quadrature_error(reference_panels);
  const double l_mean = mean_length(w.platelets());
  return {(q.sigma_yy_pa - q.reference_sigma_yy_pa) / sigma_pa,
          q.force_rms_error_n_per_m / (sigma_pa * l_mean),
          q.torque_rms_error_n / (sigma_pa * l_mean * l_mean)};
}

int quadrature_reference_panels(const DoubleLayer& ddl) {
  return ddl.quadrature == DoubleLayer::Quadrature::pieces ? 4096 : std::max(256, 16 * ddl.panels);
}

}  // namespace claydem::dem
