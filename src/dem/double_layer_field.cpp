#include "dem/double_layer_field.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "dem/contact.hpp"
#include "dem/gauss.hpp"
#include "dem/pair_kernel.hpp"
#include "core/error.hpp"

namespace claydem::dem {

double DoubleLayerStepRule::step_s(double stiffness_over_mass) const {
  if (!(stiffness_over_mass > 0.0)) return HUGE_VAL;
  return stable_time_step_s(
      stiffness_over_mass,
      1.0 + 0.25 * max_length_m * max_length_m * min_mass_kg_per_m / min_inertia_kg_m, 0.0,
      time_step_factor);
}

DoubleLayerField::DoubleLayerField(DoubleLayer model) { set_model(std::move(model)); }

void DoubleLayerField::set_model(DoubleLayer model) {
  if (!model.law) throw InputError("double layer: no pressure law");
  if (!(model.cutoff_half_gap_m > 0.0) || model.panels < 1) {
    throw InputError("double layer: the cutoff half-gap must be positive and panels >= 1");
  }
  model_ = std::move(model);
  model_.energy = std::make_shared<GapEnergy>(*model_.law, model_.floor_half_gap_m,
                                              model_.cutoff_half_gap_m);
  if (model_.pair == DoubleLayer::Pair::kernel) {
    // Both kernels follow the table (its cutoff changes between stages).
    model_.kernel = std::make_shared<PairKernel>(
        PairKernel::of_gap_energy(*model_.energy, model_.kernel_obliquity_exponent));
    if (!model_.end_separation_m.empty()) {
      model_.end_kernel = EndKernels::of_nodes(model_.end_separation_m, model_.end_length_m,
                                               model_.end_ratio_m, *model_.energy);
    }
  }
}

double DoubleLayerField::kernel_fringe_m() const {
  return model_.kernel_fringe_m > 0.0 ? model_.kernel_fringe_m : model_.kernel->range_m();
}

void DoubleLayerField::clear_held() {
  Held cleared;
  cleared.interval = held_.interval;
  cleared.evaluations = held_.evaluations;
  cleared.virial_yy = held_.virial_yy;
  cleared.stiffness_over_mass = held_.stiffness_over_mass;
  held_ = std::move(cleared);
}

bool DoubleLayerField::fresh(size_t platelets) const {
  if (held_.sources.size() != platelets || held_.force.size() != platelets) return false;
  return std::all_of(held_.sources.begin(), held_.sources.end(),
                     [](const Source& src) { return src.age == 0; });
}

void DoubleLayerField::build_candidates(const Platelets& p, const PeriodicCell& cell,
                                        const NeighborList& list, bool filter) {
  // The double layer's candidates of each platelet: its listed neighbours, less those that can
  // neither face it nor come within its window's inclination before the list is rebuilt. About
  // 70 % of listed neighbours are of these (most lie beyond an end); the per-step test in
  // evaluate_source would drop them every step. They are judged at the list's reference
  // state, with margins for all the motion the skin allows, so the choice never drops a pair
  // the per-step test keeps, and it does not depend on when it is made: forces are the same
  // bits as without it, and restarts stay bit-identical (docs/numerics.md, "Double layer").
  const size_t n = p.size();
  const auto& ref = list.reference_position_m;
  const auto& ref_angle = list.reference_angle_rad;
  const double skin = list.skin_m, height = list.reference_height_m;
  const double cos_off = model_.inclination_cos_off;
  // The pair kernel meets a platelet within its fringe beyond each end too.
  const double fringe = model_.pair == DoubleLayer::Pair::kernel ? kernel_fringe_m() : 0.0;
  std::vector<Vec2> axis(n);
  for (size_t i = 0; i < n; ++i) axis[i] = axis_of(ref_angle[i]);
  // Until the rebuild every material point stays within D_i of its affinely moved reference,
  // with 2 max D + strain reach_y < skin: two points of a listed pair move apart by less than
  // the skin, and each platelet turns by less than skin / L (D_i >= L_i |dtheta_i| / 2). The
  // factor 1.5 covers the rounding of these bounds (end points a little beyond reach_y).
  auto may_act = [&](size_t a, size_t b) {
    if (!filter) return true;
    const double la = p.length_m[a], lb = p.length_m[b];
    const Vec2 ua = axis[a], ub = axis[b];
    const double turn = 1.5 * (skin / la + skin / lb);
    if (std::abs(ub.dot(ua)) + turn <= cos_off) return false;  // stays too steep
    const Vec2 cb = minimum_image(ref[b] - ref[a], cell.width_m, height);
    const Vec2 e1 = cb - (0.5 * lb + fringe) * ub, e2 = cb + (0.5 * lb + fringe) * ub;
    // Each end's coordinate along a's axis moves by less than skin + |e| |dtheta_a|.
    const double m1 = 1.5 * skin * (1.0 + (e1.norm() + skin) / la);
    const double m2 = 1.5 * skin * (1.0 + (e2.norm() + skin) / la);
    const double p1 = e1.dot(ua), p2 = e2.dot(ua);
    const double lo = std::min(p1 - m1, p2 - m2), hi = std::max(p1 + m1, p2 + m2);
    return hi >= -0.5 * la && lo <= 0.5 * la;  // may face a
  };
  adjacency_offset_.assign(n + 1, 0);
  std::vector<std::uint8_t> act(2 * list.pairs.size());
  for (size_t k = 0; k < list.pairs.size(); ++k) {
    const auto& pr = list.pairs[k];
    act[2 * k] = may_act(pr.i, pr.j);
    act[2 * k + 1] = may_act(pr.j, pr.i);
    adjacency_offset_[pr.i + 1] += act[2 * k];
    adjacency_offset_[pr.j + 1] += act[2 * k + 1];
  }
  for (size_t i = 0; i < n; ++i) adjacency_offset_[i + 1] += adjacency_offset_[i];
  adjacency_.resize(adjacency_offset_[n]);
  std::vector<std::uint32_t> fill(adjacency_offset_.begin(), adjacency_offset_.end() - 1);
  for (size_t k = 0; k < list.pairs.size(); ++k) {
    const auto& pr = list.pairs[k];
    if (act[2 * k]) adjacency_[fill[pr.i]++] = pr.j;
    if (act[2 * k + 1]) adjacency_[fill[pr.j]++] = pr.i;
  }
}

void DoubleLayerField::update(const DoubleLayerScene& scene, bool all, int threads,
                              const DoubleLayerHoldRule& hold) {
  threads = std::max(1, threads);
  const Platelets& p = scene.platelets;
  const size_t n = p.size();
  auto& sources = held_.sources;
  auto& shares = held_.shares;
  if (sources.size() != n || shares.size() != n) {
    sources.assign(n, Source{});
    shares.assign(n, {});
    all = true;
  }
  // The motion rule weighs each source's motion since its evaluation (docs/numerics.md,
  // "Holds under FIRE"); a source with no record yet is due.
  const bool by_motion = hold.force_tolerance_n_per_m > 0.0;
  auto& places = held_.places;
  auto& motions = held_.motions;
  if (by_motion && (places.size() != n || motions.size() != n)) {
    places.assign(n, {});
    motions.assign(n, {});
    all = true;
  }
  if (by_motion) {
    moved_m_.resize(n);
    for (size_t a = 0; a < n; ++a) moved_m_[a] = motion_since_evaluation(scene, a);
  }
  // Due: every source whose hold is over (docs/numerics.md, "Multiple time steps").
  due_.clear();
  for (size_t a = 0; a < n; ++a) {
    Source& src = sources[a];
    const bool moved =
        by_motion && moved_m_[a] * motions[a].stiffness_n_per_m2 > hold.force_tolerance_n_per_m;
    if (all || moved || src.age + 1 >= src.interval) {
      due_.push_back(static_cast<std::uint32_t>(a));
    } else {
      ++src.age;
    }
  }
  thread_force_.resize(threads);
  thread_torque_.resize(threads);
  thread_shares_.resize(threads);
  const long due = static_cast<long>(due_.size());
  // Each source is evaluated on its own into a zeroed scratch array, and its shares (on itself
  // and on the candidates its rays can hit) are taken out: what a source holds does not depend
  // on the thread, so neither does the sum below.
#pragma omp parallel num_threads(threads)
  {
    const int tid = omp_get_thread_num();
    auto& sf = thread_force_[tid];
    auto& st = thread_torque_[tid];
    if (sf.size() != n) {
      sf.assign(n, Vec2::Zero());
      st.assign(n, 0.0);
    }
#pragma omp for schedule(dynamic, 8)
    for (long k = 0; k < due; ++k) {
      const std::uint32_t a = due_[k];
      Source& src = sources[a];
      src = Source{};
      src.stiffness_over_mass = evaluate_source(scene, a, rule_points(), model_.quadrature, sf,
                                                st, src.vxx, src.vyy, src.vxy);
      if (!by_motion) {
        take_shares(a, sf, st, shares[a]);
        continue;
      }
      // The stiffness this refresh measures: how much the shares changed over the motion.
      auto& fresh_shares = thread_shares_[tid];
      take_shares(a, sf, st, fresh_shares);
      if (moved_m_[a] > 0.0) {
        motions[a].measured_stiffness_n_per_m2 =
            share_change_n_per_m(shares[a], fresh_shares) / moved_m_[a];
      }
      shares[a].swap(fresh_shares);
    }
  }
  held_.force.assign(n, Vec2::Zero());
  held_.torque.assign(n, 0.0);
  held_.virial_xx = held_.virial_yy = held_.virial_xy = held_.stiffness_over_mass = 0.0;
  for (size_t a = 0; a < n; ++a) {  // source order: deterministic
    for (const auto& sh : shares[a]) {
      held_.force[sh.target] += sh.force;
      held_.torque[sh.target] += sh.torque;
    }
    const Source& src = sources[a];
    held_.virial_xx += src.vxx;
    held_.virial_yy += src.vyy;
    held_.virial_xy += src.vxy;
    held_.stiffness_over_mass = std::max(held_.stiffness_over_mass, src.stiffness_over_mass);
  }
  // The hold of each source just evaluated: as long as keeps n dt within the hold fraction of
  // the stable step of its own stiffness (taken on the lightest platelet, since its shares act
  // on others too), with dt the step that the largest stiffness gives.
  const double dt = std::min(hold.contact_step_s, hold.step.step_s(held_.stiffness_over_mass));
  const double max_interval = std::max(1, hold.max_interval);
  for (std::uint32_t a : due_) {
    Source& src = sources[a];
    src.age = 0;
    if (!by_motion) {
      const double k =
          src.stiffness_over_mass * p.mass_kg_per_m[a] / hold.step.min_mass_kg_per_m;
      const double n_hold = std::floor(hold.hold_fraction * hold.step.step_s(k) / dt);
      src.interval = static_cast<int>(std::clamp(n_hold, 1.0, max_interval));
    } else {
      // The motion rule: the time rule is off, max_interval caps the hold; record where the
      // platelets a acts on are now.
      src.interval = static_cast<int>(max_interval);
      Held::Motion& m = motions[a];
      m.angle_rad = p.angle_rad[a];
      m.stiffness_n_per_m2 =
          std::max(src.stiffness_over_mass * p.mass_kg_per_m[a], m.measured_stiffness_n_per_m2);
      places[a].clear();
      for (const auto& sh : shares[a]) {
        if (sh.target == a) continue;
        places[a].push_back(
            {minimum_image(p.position_m[sh.target] - p.position_m[a], scene.cell.width_m,
                           scene.cell.height_m),
             p.angle_rad[sh.target], sh.target});
      }
    }
  }
  held_.interval = 1;
  for (const auto& src : sources) held_.interval = std::max(held_.interval, src.interval);
  held_.evaluations += due;
}

double DoubleLayerField::motion_since_evaluation(const DoubleLayerScene& scene, size_t a) const {
  // The largest motion of an end of a against an end of a platelet its shares act on: the
  // change of their branch vector (the cell's strain included) plus both turns times the
  // half-lengths.
  const Platelets& p = scene.platelets;
  const double turn_a =
      0.5 * p.length_m[a] * std::abs(p.angle_rad[a] - held_.motions[a].angle_rad);
  double largest = 0.0;
  for (const Held::Place& place : held_.places[a]) {
    const size_t b = place.target;
    const Vec2 branch = minimum_image(p.position_m[b] - p.position_m[a], scene.cell.width_m,
                                      scene.cell.height_m);
    const double turn_b = 0.5 * p.length_m[b] * std::abs(p.angle_rad[b] - place.angle_rad);
    largest = std::max(largest, (branch - place.branch_m).norm() + turn_a + turn_b);
  }
  return largest;
}

double DoubleLayerField::share_change_n_per_m(const std::vector<Share>& before,
                                              const std::vector<Share>& after) {
  // Sum over the platelets either list acts on of |F_after - F_before| (a few to a few tens
  // of entries: a scan per entry).
  auto force_in = [](const std::vector<Share>& list, std::uint64_t target) {
    for (const Share& s : list) {
      if (s.target == target) return s.force;
    }
    return Vec2(Vec2::Zero());
  };
  double change = 0.0;
  for (const Share& s : after) change += (s.force - force_in(before, s.target)).norm();
  for (const Share& s : before) {
    const bool kept = std::any_of(after.begin(), after.end(),
                                  [&](const Share& x) { return x.target == s.target; });
    if (!kept) change += s.force.norm();
  }
  return change;
}

void DoubleLayerField::take_shares(std::uint32_t a, std::vector<Vec2>& force,
                                   std::vector<double>& torque, std::vector<Share>& out) const {
  // What source a put into the zeroed scratch (on itself and on the candidates its rays can
  // hit), taken out and the scratch zeroed again.
  out.clear();
  auto take = [&](std::uint32_t b) {
    if (!force[b].isZero(0.0) || torque[b] != 0.0) out.push_back({force[b], torque[b], b});
    force[b] = Vec2::Zero();
    torque[b] = 0.0;
  };
  take(a);
  for (std::uint32_t e = adjacency_offset_[a]; e < adjacency_offset_[a + 1]; ++e) {
    take(adjacency_[e]);
  }
}

namespace {
// One ray hit of a double-layer sample: the ray from x = c_a + s u_a along m = side n_a meets
// b's axis at x + lambda m = c_b + mu u_b; det = m x u_b (|det| = |cos| of the inclination).
// The gradients of lambda, mu and det with respect to c_b (those with respect to c_a are the
// negatives), theta_a and theta_b are closed forms of these (docs/dem.md, "Double layer").
// Nothing is initialised: the chain sets every field of the hits it returns (arrays of these
// are made per sample and piece, and zeroing them cost 2 % of the double layer).
struct RayHit {
  long b;
  Vec2 cb, ub;
  double half, lambda, mu, det;
  double l1, m1;  // d lambda / ds and d mu / ds along a's face
  double window, d_window_d_mu, d_window_d_det;
};

struct Gradient {  // of a scalar with respect to c_b, theta_a, theta_b
  Vec2 cb = Vec2::Zero();
  double ta = 0.0, tb = 0.0;
};
}  // namespace

double DoubleLayerField::evaluate_source(const DoubleLayerScene& scene, long a, int panels,
                                         DoubleLayer::Quadrature quadrature,
                                         std::vector<Vec2>& force, std::vector<double>& torque,
                                         double& vxx, double& vyy, double& vxy,
                                         double* energy) const {
  if (model_.pair == DoubleLayer::Pair::kernel) {
    return evaluate_kernel(scene, a, panels, quadrature, force, torque, vxx, vyy, vxy, energy);
  }
  const Platelets& p = scene.platelets;
  const PeriodicCell& cell = scene.cell;
  const std::vector<Vec2>& axes = scene.axes;
  const double thickness_m = scene.thickness_m;
  const DoubleLayer& ddl = model_;
  const GapEnergy& gap_energy = *ddl.energy;
  const double taper = ddl.end_taper_m > 0.0 ? ddl.end_taper_m : 0.5 * thickness_m;
  const double cos_off = ddl.inclination_cos_off, cos_span = ddl.inclination_cos_on - cos_off;
  const Vec2 ca = p.position_m[a], ua = axes[a];
  const Vec2 na(-ua.y(), ua.x());
  const double la = p.length_m[a], panel = la / panels;
  const double lambda_max = thickness_m + 2.0 * ddl.cutoff_half_gap_m;
  const double lambda_floor = thickness_m + 2.0 * ddl.floor_half_gap_m;
  // V, Pi and dPi/dh at a gap: from the table, or, for a law that solves at every call
  // (pb-direct), Pi and its slope from the law itself (V, for the windows' terms, still from
  // the table).
  const bool per_sample_law = ddl.law->solves_per_call();
  auto pressure_at = [&](double h) {
    GapEnergy::Point e = gap_energy.at(h);
    if (per_sample_law && h < ddl.cutoff_half_gap_m) {
      const pb::PressureSample ps = ddl.law->evaluate(std::max(h, ddl.floor_half_gap_m));
      e.pressure_pa = ps.pressure_pa;
      e.dpressure_dh_pa_per_m = h > ddl.floor_half_gap_m ? ps.dpressure_dh_pa_per_m : 0.0;
    }
    return e;
  };
  // Candidates on each side of a, with the span of a's axis they cover and a lower bound on
  // their distance from a's line (at one of their ends), sorted by that bound: a ray stops
  // searching once the bound exceeds the nearest hit so far. The ray from c_a + s u_a along
  // m = side n_a meets b's axis at lambda = l0 + l1 s, mu = m0 + m1 s, with det = m x u_b.
  struct Candidate {
    long b;
    Vec2 cb, ub;
    double half, s_lo, s_hi, d_lo;
    double det, l0, l1, m0, m1;
  };
  thread_local std::vector<Candidate> sides[2];
  sides[0].clear();
  sides[1].clear();
  for (std::uint32_t e = adjacency_offset_[a]; e < adjacency_offset_[a + 1]; ++e) {
    const long b = adjacency_[e];
    const Vec2 cb = ca + minimum_image(p.position_m[b] - ca, cell.width_m, cell.height_m);
    const Vec2 ub = axes[b];
    const double half = 0.5 * p.length_m[b];
    if (std::abs(ub.dot(ua)) <= cos_off) continue;  // too steep: its window is zero
    const auto [d1, d2, s_lo, s_hi] = facing_span(ca, ua, na, la, cb, ub, half);
    if (s_lo > s_hi) continue;  // no part of b faces a
    const bool crosses = (d1 > 0) != (d2 > 0);
    const double d_lo = crosses ? 0.0 : std::min(std::abs(d1), std::abs(d2));
    // Every ray meets b beyond the cutoff: b adds nothing, and what it shields is farther.
    if (d_lo >= lambda_max) continue;
    auto add = [&](int side) {
      const Vec2 m = (side == 0 ? -1.0 : 1.0) * na, r0 = cb - ca;
      const double det = cross(m, ub);
      sides[side].push_back({b, cb, ub, half, s_lo, s_hi, d_lo, det, cross(r0, ub) / det,
                             -cross(ua, ub) / det, cross(r0, m) / det, -cross(ua, m) / det});
    };
    if (d1 < 0 || d2 < 0) add(0);
    if (d1 > 0 || d2 > 0) add(1);
  }
  for (auto& list : sides) {
    std::sort(list.begin(), list.end(), [](const Candidate& x, const Candidate& y) {
      return x.d_lo < y.d_lo || (x.d_lo == y.d_lo && x.b < y.b);
    });
  }
  double stiffness = 0.0, e_sum = 0.0;
  for (int side = 0; side < 2; ++side) {
    const double sg = side == 0 ? -1.0 : 1.0;
    const Vec2 m = sg * na;  // ray direction, away from the face
    const auto& list = sides[side];
    if (list.empty()) continue;
    // W = S((half - |mu|) / taper) S((|det| - cos_off) / span), and its slopes.
    auto set_window = [&](RayHit& hit) {
      const double ze = (hit.half - std::abs(hit.mu)) / std::min(taper, hit.half);
      const double zi = (std::abs(hit.det) - cos_off) / cos_span;
      const double we = smoothstep(ze), wi = smoothstep(zi);
      hit.window = we * wi;
      hit.d_window_d_mu =
          -wi * smoothstep_slope(ze) * (hit.mu > 0 ? 1.0 : -1.0) / std::min(taper, hit.half);
      hit.d_window_d_det = we * smoothstep_slope(zi) * (hit.det > 0 ? 1.0 : -1.0) / cos_span;
    };
    // What one gap sample (or a piece's integral) hit by the ray contributes, as coefficients
    // of the gradients of its lambda, mu and det: de = cl dlambda + cm dmu + cd ddet, with
    // cl_s, cl_lambda, cl_mu and cm_mu the same weighted by s, lambda and mu (along a piece
    // these vary, the hit's geometry does not, so the samples of a piece add up).
    struct Share {
      double cl = 0, cl_s = 0, cl_lambda = 0, cl_mu = 0, cm = 0, cm_mu = 0, cd = 0, stiff = 0;
      void add(const Share& o) {
        cl += o.cl, cl_s += o.cl_s, cl_lambda += o.cl_lambda, cl_mu += o.cl_mu;
        cm += o.cm, cm_mu += o.cm_mu, cd += o.cd, stiff += o.stiff;
      }
    };
    // The force, torques, virial and stiffness of a share (closed-form gradients of lambda,
    // mu and det; docs/dem.md, "Double layer").
    auto apply = [&](const RayHit& hk, const Share& c) {
      const Vec2 nb(-hk.ub.y(), hk.ub.x());
      const double inv = 1.0 / hk.det;
      const double cab = cross(ua, hk.ub), cnb = cross(na, hk.ub), cmn = cross(m, nb);
      const Vec2 dl_cb = -inv * nb;
      const double dl_ta = inv * (-c.cl_s * cnb + c.cl_lambda * sg * cab);
      const double dl_tb = -inv * c.cl_mu;
      const Vec2 dm_cb = inv * Vec2(m.y(), -m.x());
      const double rxu = cross(hk.cb - ca, ua);    // (c_b - x) x u_a, the same for every s
      const Vec2 f = c.cl * dl_cb + c.cm * dm_cb;  // on a: -de/dc_a = +de/dc_b
      const double de_dta = dl_ta + inv * sg * (cab * c.cm_mu - rxu * c.cm) - c.cd * sg * cab;
      const double de_dtb = dl_tb - inv * cmn * c.cm_mu + c.cd * cmn;
      force[a] += f;
      force[hk.b] -= f;
      torque[a] -= de_dta;
      torque[hk.b] -= de_dtb;
      const Vec2 branch = hk.cb - ca;  // Love-Weber, as for pairs
      vxx -= f.x() * branch.x();
      vyy -= f.y() * branch.y();
      vxy -= 0.5 * (f.x() * branch.y() + f.y() * branch.x());
      stiffness += 0.5 * c.stiff * inv * inv;
    };
    // The hits along a ray, nearest first, for as long as the ones in front let some through
    // (window < 1): e = sum_k P_k W_k V_k with P_k = prod_{j<k} (1 - W_j). So e is continuous
    // wherever a window fades, a platelet ends or two lines cross (with only the nearest two,
    // a third popped in where the second ended behind a fading first). One pass over the
    // candidates, nearest bound first: each that the ray at s meets within the cutoff goes in
    // by its lambda (of two at the same lambda the earlier in the list, the other dropped),
    // the chain ends at its first opaque hit (window 1) or at kMaxHits, and the pass once the
    // bound reaches the chain's last lambda there: no candidate beyond can enter. A platelet
    // beyond the cutoff would shield only farther ones: no hit then, and no energy.
    constexpr int kMaxHits = 8;
    auto chain = [&](double s, RayHit* hits) {
      int n = 0;
      double stop = lambda_max;  // lambdas at or beyond this cannot enter the chain
      for (const auto& c : list) {
        if (c.d_lo >= stop) break;
        if (s < c.s_lo || s > c.s_hi) continue;
        const double lambda = c.l0 + c.l1 * s;
        if (!(lambda > 0.0 && lambda < stop)) continue;
        const double mu = c.m0 + c.m1 * s;
        if (!(std::abs(mu) < c.half)) continue;
        int k = n;
        while (k > 0 && hits[k - 1].lambda > lambda) --k;
        if (k > 0 && hits[k - 1].lambda == lambda) continue;
        const int kept = std::min(n + 1, kMaxHits);
        for (int j = kept - 1; j > k; --j) hits[j] = hits[j - 1];
        hits[k] = {c.b, c.cb, c.ub, c.half, lambda, mu, c.det, c.l1, c.m1, 0.0, 0.0, 0.0};
        set_window(hits[k]);
        // Only the chain's last hit can be opaque, so the hits in front of k are not: a new
        // opaque hit ends the chain at itself.
        n = hits[k].window >= 1.0 ? k + 1 : kept;
        if (n == kMaxHits || hits[n - 1].window >= 1.0) stop = hits[n - 1].lambda;
      }
      return n;
    };
    // P_k = prod_{j<k} (1 - W_j), and T_k = W_k V_k + (1 - W_k) T_{k+1}: what shows from the
    // k-th hit on, for V (or its integral along a piece) given per hit.
    auto show_through = [](const RayHit* hits, int n, const auto& value, double* p_front,
                           double* tail) {
      p_front[0] = 1.0;
      for (int k = 1; k < n; ++k) p_front[k] = p_front[k - 1] * (1.0 - hits[k - 1].window);
      tail[n] = 0.0;
      for (int k = n - 1; k >= 0; --k)
        tail[k] = hits[k].window * value(k) + (1.0 - hits[k].window) * tail[k + 1];
    };
    // One sample of the integrand at s with weight w (per unit length of the face: half the
    // rule's weight, for the neighbour samples the same gap from its side). `local`, where
    // given, holds each hit's interpolant about a nearby gap, used where it holds. With `sum`
    // the shares are added there (per hit) rather than applied.
    auto sample_hits = [&](const RayHit* hits, int n, double s, double w,
                           const GapEnergy::Local* local, Share* sum) {
      double pressure[kMaxHits], v[kMaxHits], dpdh[kMaxHits], p_front[kMaxHits], tail[kMaxHits + 1];
      for (int k = 0; k < n; ++k) {
        const double h = 0.5 * (hits[k].lambda - thickness_m);
        const GapEnergy::Point e = local && local[k].holds(h) ? local[k].at(h) : pressure_at(h);
        pressure[k] = e.pressure_pa;
        dpdh[k] = e.dpressure_dh_pa_per_m;
        v[k] = e.v;
      }
      show_through(
          hits, n, [&](int k) { return v[k]; }, p_front, tail);  // dV/dlambda = -Pi
      if (energy) e_sum += w * tail[0];
      for (int k = 0; k < n; ++k) {
        const RayHit& hk = hits[k];
        const double wk = p_front[k] * hk.window;
        const double coef_w = w * p_front[k] * (v[k] - tail[k + 1]);
        const double coef_l = -w * wk * pressure[k];
        if (coef_w == 0.0 && coef_l == 0.0) continue;
        const double cm = coef_w * hk.d_window_d_mu;
        const Share share{
            coef_l, coef_l * s, coef_l * hk.lambda,         coef_l * hk.mu,
            cm,     cm * hk.mu, coef_w * hk.d_window_d_det, std::abs(dpdh[k]) * w * wk};
        if (sum) {
          sum[k].add(share);
        } else {
          apply(hk, share);
        }
      }
    };
    auto sample = [&](double s, double w) {
      RayHit hits[kMaxHits];
      const int n = chain(s, hits);
      if (n > 0) sample_hits(hits, n, s, w, nullptr, nullptr);
    };
    if (quadrature == DoubleLayer::Quadrature::panels) {
      for (int q = 0; q < panels; ++q) {
        for (int g = 0; g < 4; ++g) {
          sample(-0.5 * la + panel * (q + 0.5 + 0.5 * gauss::kNode4[g]),
                 0.5 * 0.5 * panel * gauss::kWeight4[g]);
        }
      }
      continue;
    }
    // Pieces (docs/numerics.md, "Quadrature error"). Along a's face, each candidate's line is
    // lambda = l0 + l1 s, mu = m0 + m1 s. The integrand is smooth between the points where a
    // candidate ends or its taper starts, where its line crosses a's (lambda = 0) or the
    // cutoff (lambda = lambda_max), and where two candidates' lines cross: cut the face there.
    thread_local std::vector<double> cuts;
    cuts.clear();
    const double s_min = -0.5 * la, s_max = 0.5 * la;
    auto add_cut = [&](double s) {
      if (s > s_min && s < s_max) cuts.push_back(s);
    };
    // Only candidates that some ray can see need cuts. In the order of their lower bound on
    // lambda (the list's order), a candidate is hidden where nearer ones are fully on (every
    // window 1) at a lambda below that bound; one hidden along all of its span is left out.
    struct Span {
      double lo, hi, lambda_top;
    };
    thread_local std::vector<Span> pending;  // fully-on spans not yet below the bound
    thread_local std::vector<Span> covered;  // their union once below it (sorted, disjoint)
    thread_local std::vector<std::array<double, 4>> lines;  // l0, l1 and the span of the visible
    pending.clear();
    covered.clear();
    lines.clear();
    auto cover = [&](double lo, double hi) {
      Span merged{lo, hi, 0.0};
      size_t out = 0;
      for (const Span& c : covered) {
        if (c.hi < merged.lo || c.lo > merged.hi) {
          covered[out++] = c;
        } else {
          merged.lo = std::min(merged.lo, c.lo);
          merged.hi = std::max(merged.hi, c.hi);
        }
      }
      covered.resize(out);
      covered.push_back(merged);
    };
    for (const auto& c : list) {
      for (size_t k = 0; k < pending.size();) {
        if (pending[k].lambda_top < c.d_lo) {
          cover(pending[k].lo, pending[k].hi);
          pending[k] = pending.back();
          pending.pop_back();
        } else {
          ++k;
        }
      }
      const double det = c.det, l0 = c.l0, l1 = c.l1, m0 = c.m0, m1 = c.m1;
      const double te = std::min(taper, c.half);
      const double span_lo = std::max(c.s_lo, s_min), span_hi = std::min(c.s_hi, s_max);
      bool hidden = false;
      for (const Span& v : covered) hidden = hidden || (v.lo <= span_lo && v.hi >= span_hi);
      if (std::abs(det) >= ddl.inclination_cos_on) {  // where c itself is fully on
        const double a1 = (te - c.half - m0) / m1, a2 = (c.half - te - m0) / m1;
        const double lo = std::max(span_lo, std::min(a1, a2)),
                     hi = std::min(span_hi, std::max(a1, a2));
        const double top = std::max(l0 + l1 * lo, l0 + l1 * hi);
        if (lo < hi && l0 + l1 * lo > 0.0 && l0 + l1 * hi > 0.0 && top < lambda_max) {
          pending.push_back({lo, hi, top});
        }
      }
      if (hidden) continue;
      for (double mu : {-c.half, c.half, te - c.half, c.half - te}) add_cut((mu - m0) / m1);
      if (l1 != 0.0) {
        add_cut(-l0 / l1);
        add_cut((lambda_max - l0) / l1);
        add_cut((lambda_floor - l0) / l1);  // Pi is held below the floor: a kink in Pi
      }
      // A crossing matters only where both lines face a (within both spans), in front of the
      // face and within the cutoff.
      for (const auto& other : lines) {
        if (other[1] == l1) continue;
        const double sx = (l0 - other[0]) / (other[1] - l1), lx = l0 + l1 * sx;
        if (sx > std::max(span_lo, other[2]) && sx < std::min(span_hi, other[3]) && lx > 0.0 &&
            lx < lambda_max) {
          add_cut(sx);
        }
      }
      lines.push_back({l0, l1, span_lo, span_hi});
    }
    cuts.push_back(s_min);
    cuts.push_back(s_max);
    std::sort(cuts.begin(), cuts.end());
    for (size_t piece = 0; piece + 1 < cuts.size(); ++piece) {
      const double s0 = cuts[piece], s1 = cuts[piece + 1], len = s1 - s0, sm = 0.5 * (s0 + s1);
      if (!(len > 0.0)) continue;
      RayHit hits[kMaxHits];
      const int n = chain(sm, hits);
      if (n == 0) continue;
      bool varies = false;  // a window varies along the piece (it spans t/2 of the hit platelet)
      for (int k = 0; k < n; ++k) {
        varies = varies || std::abs(hits[k].mu) > hits[k].half - std::min(taper, hits[k].half);
      }
      if (varies) {
        // 6-point Gauss (exact to degree 11): the window is a quintic in s there, times a
        // smooth V. (4 points left the forces 5e-5 of the largest away from the energy's
        // gradient in the random-assembly test, from the pieces' moving ends; 6, 4e-8.) The
        // hits are the same along the piece, each with its lambda and mu linear in s: no
        // search per sample, and mostly no table lookup either (the gaps stay within the
        // interpolant's interval at the middle).
        RayHit at_s[kMaxHits];
        // (per thread, not per piece: zeroing them cost 4 % of the double layer; each is set
        // for the piece's n hits before it is read)
        thread_local GapEnergy::Local local[kMaxHits];
        thread_local Share sum[kMaxHits];
        for (int k = 0; k < n; ++k) sum[k] = Share{};
        // (not for a law that solves at every call: it gives Pi at each point)
        const GapEnergy::Local* expansions = per_sample_law ? nullptr : local;
        if (expansions != nullptr) {
          for (int k = 0; k < n; ++k)
            local[k] = gap_energy.local(0.5 * (hits[k].lambda - thickness_m));
        }
        for (int g = 0; g < 6; ++g) {
          const double sigma = 0.5 * len * gauss::kNode6[g];
          for (int k = 0; k < n; ++k) {
            at_s[k] = hits[k];
            at_s[k].lambda += hits[k].l1 * sigma;
            at_s[k].mu += hits[k].m1 * sigma;
            set_window(at_s[k]);
          }
          sample_hits(at_s, n, sm + sigma, 0.5 * 0.5 * len * gauss::kWeight6[g], expansions, sum);
        }
        for (int k = 0; k < n; ++k) apply(hits[k], sum[k]);
        continue;
      }
      // Every window is constant here, and each gap is linear in s, h = h_m + k sigma with
      // sigma = s - sm and k = dh/ds. Where the gaps stay within one interval of the table, V
      // is one quintic along the piece: with a = k len / 2 and c_i = V^(i)(h_m) / i!, the
      // integrals of V, Pi and sigma Pi are
      //   len (c0 + c2 a^2/3 + c4 a^4/5),  -len (c1 + c3 a^2 + c5 a^4) / 2,
      //   -k len^3 (c2/12 + c4 a^2/10),
      // exactly. Elsewhere, with U' = -V and V' = -2 Pi, they are
      //   (U0 - U1) / k,  (V0 - V1) / (2 k),  (IV - len (V0 + V1) / 2) / (2 k);
      // where V changes by a fraction tau along the piece these lose digits (the last keeps
      // about tau^3 / 12 of them), and below tau = 5 % 4-point Gauss is used instead (exact to
      // (Delta h / decay length)^8). A law that solves at every call (pb-direct) gives Pi at
      // those Gauss points, always taken then instead of the local expansion.
      struct Integrals {
        double iv = 0.0, j0 = 0.0, j1 = 0.0, stiff = 0.0;
      };
      thread_local Integrals in[kMaxHits];  // (as local and sum above)
      for (int k = 0; k < n; ++k) {
        const RayHit& hk = hits[k];
        Integrals& q = in[k];
        q = Integrals{};
        const double hm = 0.5 * (hk.lambda - thickness_m), kh = 0.5 * hk.l1;
        const double h0 = hm - 0.5 * len * kh, h1 = hm + 0.5 * len * kh;
        if (!per_sample_law) {
          GapEnergy::Local l;
          if (gap_energy.local_over(hm, h0, h1, l)) {
            const double* c = l.c;
            const double a2 = 0.25 * len * len * kh * kh;
            constexpr double k3 = 1.0 / 3, k5 = 1.0 / 5, k10 = 1.0 / 10, k12 = 1.0 / 12;
            q.iv = len * (c[0] + a2 * (k3 * c[2] + a2 * k5 * c[4]));
            q.j0 = -0.5 * len * (c[1] + a2 * (c[3] + a2 * c[5]));
            q.j1 = -kh * len * len * len * (k12 * c[2] + a2 * k10 * c[4]);
            q.stiff = len * std::abs(c[2]);
            continue;
          }
        }
        const GapEnergy::Point e0 = gap_energy.at(h0), e1 = gap_energy.at(h1);
        if (!(std::abs(e0.v - e1.v) > 0.05 * std::max(std::abs(e0.v), std::abs(e1.v)))) {
          for (int g = 0; g < 4; ++g) {
            const double sigma = 0.5 * len * gauss::kNode4[g], wg = 0.5 * len * gauss::kWeight4[g];
            const GapEnergy::Point e = pressure_at(hm + kh * sigma);
            q.iv += wg * e.v;
            q.j0 += wg * e.pressure_pa;
            q.j1 += wg * sigma * e.pressure_pa;
            q.stiff += wg * std::abs(e.dpressure_dh_pa_per_m);
          }
        } else {
          q.iv = (e0.u - e1.u) / kh;
          q.j0 = (e0.v - e1.v) / (2.0 * kh);
          q.j1 = (q.iv - 0.5 * len * (e0.v + e1.v)) / (2.0 * kh);
          q.stiff = std::abs(e0.pressure_pa - e1.pressure_pa) / std::abs(kh);
        }
      }
      // As for a sample, with the integrals for V and Pi; per unit length the weight is 1/2.
      double p_front[kMaxHits], tail[kMaxHits + 1];
      show_through(
          hits, n, [&](int k) { return in[k].iv; }, p_front, tail);
      if (energy) e_sum += 0.5 * tail[0];
      for (int k = 0; k < n; ++k) {
        const RayHit& hk = hits[k];
        const Integrals& q = in[k];
        const double wk = p_front[k] * hk.window;
        const double coef_w = 0.5 * p_front[k] * (q.iv - tail[k + 1]);
        const double cl0 = -0.5 * wk * q.j0, cl1 = -0.5 * wk * q.j1;
        if (cl0 == 0.0 && cl1 == 0.0 && coef_w == 0.0) continue;
        const double cm = coef_w * hk.d_window_d_mu;
        apply(hk, {cl0, cl0 * sm + cl1, cl0 * hk.lambda + cl1 * hk.l1, cl0 * hk.mu + cl1 * hk.m1,
                   cm, cm * hk.mu, coef_w * hk.d_window_d_det, 0.5 * wk * q.stiff});
      }
    }
  }
  if (energy) *energy += e_sum;
  // Both samplings of a gap load the same pair: count the stiffness twice.
  return 2.0 * stiffness / p.mass_kg_per_m[a];
}

double DoubleLayerField::energy_j_per_m(const DoubleLayerScene& scene) const {
  const size_t n = scene.platelets.size();
  std::vector<Vec2> f(n, Vec2::Zero());
  std::vector<double> t(n, 0.0);
  double e = 0.0, xx = 0, yy = 0, xy = 0;
  for (long a = 0; a < static_cast<long>(n); ++a) {
    evaluate_source(scene, a, rule_points(), model_.quadrature, f, t, xx, yy, xy, &e);
  }
  return e;
}

double DoubleLayerField::evaluate_all(const DoubleLayerScene& scene, int panels,
                                      DoubleLayer::Quadrature rule, int threads,
                                      std::vector<Vec2>& f, std::vector<double>& t) const {
  threads = std::max(1, threads);
  const long n = static_cast<long>(scene.platelets.size());
  // As update: each source into zeroed scratch, its shares taken out, and the shares summed
  // in source order (the same bits for any thread count).
  std::vector<std::vector<Share>> shares(n);
  std::vector<double> yy(n, 0.0);
#pragma omp parallel num_threads(threads)
  {
    std::vector<Vec2> sf(n, Vec2::Zero());
    std::vector<double> st(n, 0.0);
#pragma omp for schedule(dynamic, 8)
    for (long a = 0; a < n; ++a) {
      double xx = 0.0, xy = 0.0;
      evaluate_source(scene, a, panels, rule, sf, st, xx, yy[a], xy);
      take_shares(static_cast<std::uint32_t>(a), sf, st, shares[a]);
    }
  }
  f.assign(n, Vec2::Zero());
  t.assign(n, 0.0);
  double sum_yy = 0.0;
  for (long a = 0; a < n; ++a) {
    for (const auto& sh : shares[a]) {
      f[sh.target] += sh.force;
      t[sh.target] += sh.torque;
    }
    sum_yy += yy[a];
  }
  return sum_yy / scene.cell.area_m2();
}

}  // namespace claydem::dem
