#include "dem/world.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "dem/ordered_sum.hpp"
#include "io/atomic_file.hpp"
#include "io/binary.hpp"
#include "core/error.hpp"

namespace claydem::dem {

World::World(Platelets platelets, PeriodicCell cell, double thickness_m, double density,
             ContactLaw contact, Numerics numerics)
    : p_(std::move(platelets)),
      cell_(cell),
      thickness_m_(thickness_m),
      density_kg_per_m3_(density),
      numerics_(numerics),
      contact_(contact) {
  if (p_.size() == 0) throw InputError("the sample has no platelets");
  if (!(numerics_.mass_scale > 0.0)) throw InputError("mass_scale must be positive");
  if (!(numerics_.time_step_factor > 0.0 && numerics_.time_step_factor <= 1.0)) {
    throw InputError("time_step_factor must be in (0, 1]");
  }
  p_.set_masses(density_kg_per_m3_, thickness_m_, numerics_.mass_scale);
  double max_len = 0.0, min_m = HUGE_VAL, min_i = HUGE_VAL;
  for (size_t i = 0; i < p_.size(); ++i) {
    max_len = std::max(max_len, p_.length_m[i]);
    min_m = std::min(min_m, p_.mass_kg_per_m[i]);
    min_i = std::min(min_i, p_.inertia_kg_m[i]);
  }
  dt_ = contact_time_step_s(contact_, min_m, min_i, max_len, numerics_.time_step_factor);
  dt_contact_ = dt_;
  min_mass_ = min_m;
  min_inertia_ = min_i;
  max_length_ = max_len;
  laws_.push_back(std::make_shared<ContactPairLaw>(contact_, thickness_m_));
  refresh_forces();
}

void World::add_law(std::shared_ptr<const PairLaw> law) {
  laws_.push_back(std::move(law));
  neighbors_.reference_position_m.clear();  // the range may have grown
  refresh_forces();
}

void World::set_contact_law(const ContactLaw& contact, bool refresh) {
  contact_ = contact;
  laws_.front() = std::make_shared<ContactPairLaw>(contact_, thickness_m_);
  candidates_build_ = -1;  // its range may have changed
  dt_contact_ = contact_time_step_s(contact_, min_mass_, min_inertia_, max_length_,
                                    numerics_.time_step_factor);
  if (!refresh) return;
  refresh_forces();
  update_time_step();
}

void World::set_double_layer(DoubleLayer ddl, bool refresh) {
  // A new model keeps the held evaluation (a stage resumed mid-hold goes on bit for bit).
  if (ddl_) {
    ddl_->set_model(std::move(ddl));
  } else {
    ddl_.emplace(std::move(ddl));
  }
  candidates_build_ = -1;  // the candidates depend on the cutoff
  if (!refresh) return;
  neighbors_.reference_position_m.clear();  // the range has grown
  refresh_forces();
  update_time_step();
}

DoubleLayerHoldRule World::double_layer_hold_rule() const {
  return {{numerics_.time_step_factor, max_length_, min_mass_, min_inertia_},
          dt_contact_,
          numerics_.double_layer_max_interval,
          numerics_.double_layer_hold_fraction,
          numerics_.solver == Solver::fire
              ? numerics_.double_layer_hold_force_fraction * stage_force_tolerance_n_per_m_
              : 0.0};
}

void World::update_time_step() {
  // The double layer's stiffness dPi/dh grows without bound as gaps close: the step follows it
  // (docs/dem.md, "Adaptive time step"), never exceeding the contact law's own.
  dt_ = ddl_ ? std::min(dt_contact_, double_layer_hold_rule().step.step_s(
                                         ddl_->held().stiffness_over_mass))
             : dt_contact_;
}

void World::build_candidates() {
  // The pair laws' candidates: listed pairs whose centres may come within the half-lengths plus
  // the largest pair-law range before the next rebuild. Two points of a listed pair move apart
  // by less than the skin until then (see build_adjacency; times 1.5 for rounding), so a pair
  // left out here would be skipped by the reach test in compute_forces at every step. Its
  // contact history is cleared now, as that test would have cleared it: the forces are the
  // same bits with and without the filter. With the double layer on, the list reaches
  // t + 2 h_cut, and nearly all of its pairs are of these.
  const double law_range = pair_law_range_m();
  const auto& ref = neighbors_.reference_position_m;
  const double margin = 1.5 * neighbors_.skin_m, height = neighbors_.reference_height_m;
  auto& pairs = neighbors_.pairs;
  contact_candidates_.clear();
  for (size_t k = 0; k < pairs.size(); ++k) {
    const size_t i = pairs[k].i, j = pairs[k].j;
    const double reach = 0.5 * (p_.length_m[i] + p_.length_m[j]) + law_range + margin;
    const Vec2 branch = minimum_image(ref[j] - ref[i], cell_.width_m, height);
    if (!numerics_.candidate_filter || branch.squaredNorm() < reach * reach) {
      contact_candidates_.push_back(static_cast<std::uint32_t>(k));
    } else {
      pairs[k].history = ContactHistory{};
    }
  }
  // Each platelet's candidates, in candidate order (entry 2k + 0 if it is pair k's i, + 1 if
  // its j): compute_forces sums each platelet's pair forces in that order.
  const size_t n = p_.size();
  incidence_offset_.assign(n + 1, 0);
  for (std::uint32_t k : contact_candidates_) {
    ++incidence_offset_[pairs[k].i + 1];
    ++incidence_offset_[pairs[k].j + 1];
  }
  for (size_t i = 0; i < n; ++i) incidence_offset_[i + 1] += incidence_offset_[i];
  incidence_.resize(incidence_offset_[n]);
  std::vector<std::uint32_t> fill(incidence_offset_.begin(), incidence_offset_.end() - 1);
  for (size_t k = 0; k < contact_candidates_.size(); ++k) {
    const auto& pr = pairs[contact_candidates_[k]];
    incidence_[fill[pr.i]++] = static_cast<std::uint32_t>(2 * k);
    incidence_[fill[pr.j]++] = static_cast<std::uint32_t>(2 * k + 1);
  }
  if (ddl_) ddl_->build_candidates(p_, cell_, neighbors_, numerics_.candidate_filter);
  candidates_build_ = neighbors_.builds;
}

double World::pair_law_range_m() const {
  double range = 0.0;
  for (const auto& law : laws_) range = std::max(range, law->range_m());
  return range;
}

void World::refresh_forces() {
  double range = pair_law_range_m();
  if (ddl_) range = std::max(range, ddl_->model().range_m(thickness_m_));
  const double skin =
      (ddl_ ? numerics_.double_layer_skin_fraction : numerics_.skin_fraction) * thickness_m_;
  if (neighbors_.needs_rebuild(p_, cell_, numerics_.threads) || neighbors_.range_m != range ||
      neighbors_.skin_m != skin) {
    neighbors_.build(p_, cell_, range, skin);
  }
  compute_forces();
  observe();
}

void World::kick_one(long i, double half_dt) {
  const double alpha = numerics_.damping_coefficient;
  Vec2 f = p_.force_n_per_m[i];
  double tq = p_.torque_n[i];
  Vec2& v = p_.velocity_m_per_s[i];
  double& w = p_.angular_velocity_rad_per_s[i];
  if (numerics_.damping == Damping::local) {
    // Cundall: oppose each component's motion with a fraction of its unbalanced force.
    for (int d = 0; d < 2; ++d) f[d] -= alpha * std::abs(f[d]) * (v[d] > 0 ? 1 : v[d] < 0 ? -1 : 0);
    tq -= alpha * std::abs(tq) * (w > 0 ? 1 : w < 0 ? -1 : 0);
  } else if (numerics_.damping == Damping::viscous) {
    f -= alpha * p_.mass_kg_per_m[i] * v;
    tq -= alpha * p_.inertia_kg_m[i] * w;
  }
  v += (half_dt / p_.mass_kg_per_m[i]) * f;
  w += (half_dt / p_.inertia_kg_m[i]) * tq;
}

void World::step() {
  if (numerics_.solver == Solver::fire) {
    step_fire();
  } else {
    step_dynamics();
  }
}

void World::drift(double dt, double stretch, bool kick_first) {
  const int threads = std::max(1, numerics_.threads);
  // The servo strains the cell by a small fraction a step (about 1e-5 at the default rates, a
  // fifth at the largest the parallel stack's tests use); half the height in one step is a
  // servo that outruns the step, and it would fold the cell next.
  if (!(std::abs(stretch - 1.0) < 0.5)) {
    throw DivergenceError(
        DivergenceError::Cause::cell_runaway,
        fmt::format("step {}: the servo would strain the cell by {:.3g} in one step (the stress "
                    "is {:.4g} Pa against its target {:.4g} Pa)",
                    step_, stretch - 1.0, stress_.yy, servo_.target_sigma_yy_pa));
  }
  cell_.height_m *= stretch;
  const long n = static_cast<long>(p_.size());
  const bool listed = neighbors_.reference_position_m.size() == p_.size();
  double worst = 0.0;  // the rebuild test, fused into the drift
#pragma omp parallel for num_threads(threads) schedule(static) reduction(max : worst)
  for (long i = 0; i < n; ++i) {
    if (kick_first) kick_one(i, 0.5 * dt);
    Vec2& x = p_.position_m[i];
    x += dt * p_.velocity_m_per_s[i];
    p_.angle_rad[i] += dt * p_.angular_velocity_rad_per_s[i];
    x.y() *= stretch;  // the cell's affine motion
    x.x() -= cell_.width_m * std::floor(x.x() / cell_.width_m);
    x.y() -= cell_.height_m * std::floor(x.y() / cell_.height_m);
    if (listed) {
      worst = std::max(worst,
                       neighbors_.end_displacement_m(i, x, p_.angle_rad[i], p_.length_m[i], cell_));
    }
  }
  if (!listed || neighbors_.rebuild_due(worst, cell_)) {
    neighbors_.build(p_, cell_, neighbors_.range_m, neighbors_.skin_m);
  }
}

void World::step_dynamics() {
  // Parallel regions a step: kick + drift, forces, kick, observe. Every sum adds its terms in
  // a fixed order, so a run is the same bits on any thread count (docs/numerics.md, "Threads").
  const int threads = std::max(1, numerics_.threads);
  const double stretch =
      control_ != HeightControl::fixed ? 1.0 + cell_.strain_rate_per_s * dt_ : 1.0;
  drift(dt_, stretch, true);
  const long n = static_cast<long>(p_.size());
  compute_forces(false);  // the double layer of the sources whose hold is over
  long bad = -1;  // a platelet with a non-finite state
#pragma omp parallel for num_threads(threads) schedule(static) reduction(max : bad)
  for (long i = 0; i < n; ++i) {
    kick_one(i, 0.5 * dt_);
    if (!finite_state(i)) bad = std::max(bad, i);
  }
  ++step_;
  time_s_ += dt_;
  observe();
  if (control_ == HeightControl::stress_servo) {
    cell_.strain_rate_per_s = servo_.update(stress_.yy, dt_);
  }
  update_time_step();
  check_divergence(bad);
}

void World::reset_fire() {
  fire_.dt_factor = 1.0;
  fire_.alpha = numerics_.fire.alpha_start;
  fire_.positive_steps = 0;
  for (auto& v : p_.velocity_m_per_s) v.setZero();
  for (auto& w : p_.angular_velocity_rad_per_s) w = 0.0;
}

void World::relaxation_masses(std::vector<double>& mass, std::vector<double>& inertia) const {
  // dt0 = dt_contact_ is the contact law's stable step on the lightest platelet (eq. D3: omega^2
  // = 48 k / m for a rod), so a platelet of mass min_mass (1 + k_dl / kn) is as stable at dt0
  // with its double layer's stiffness k_dl (World::double_layer_hold_rule: the same 48) as the
  // lightest one is with contacts alone. Every platelet gets that mass: the ones the double
  // layer holds stiffly are heavier, the long ones lighter, and all move at about one period.
  const size_t n = p_.size();
  mass.resize(n);
  inertia.resize(n);
  const double kn = std::max(contact_.normal_stiffness_pa, contact_.tangential_stiffness_pa);
  const auto* sources = ddl_ && ddl_->held().sources.size() == n ? &ddl_->held().sources : nullptr;
  for (size_t i = 0; i < n; ++i) {
    const double k_dl = sources ? (*sources)[i].stiffness_over_mass * p_.mass_kg_per_m[i] : 0.0;
    mass[i] = min_mass_ * (1.0 + k_dl / kn);
  }
  if (numerics_.fire.masses == FireMasses::true_ratios) {
    // One factor for all: each platelet at least as heavy as its own scaled mass above, so
    // still stable at dt0, and every mass and inertia in the true ratios.
    double factor = 0.0;
    for (size_t i = 0; i < n; ++i) factor = std::max(factor, mass[i] / p_.mass_kg_per_m[i]);
    for (size_t i = 0; i < n; ++i) mass[i] = factor * p_.mass_kg_per_m[i];
  }
  for (size_t i = 0; i < n; ++i) inertia[i] = mass[i] * p_.length_m[i] * p_.length_m[i] / 12.0;
}

void World::step_fire() {
  // FIRE 2.0 with semi-implicit Euler (docs/numerics.md, "Relaxation solver"): the power P of
  // the forces decides, then v += dt F / m, v mixes toward F, x += dt v. Velocities are in the
  // masses' metric (|v|^2 = sum m v^2 + I omega^2, |F|^2 = sum F^2 / m + T^2 / I), so the
  // mixing does not depend on units. No half step back on a reset: every move is then one that
  // the contacts' tangential springs integrate (dt v is the true displacement of the step).
  const FireParams& fp = numerics_.fire;
  const int threads = std::max(1, numerics_.threads);
  const long n = static_cast<long>(p_.size());
  relaxation_masses(fire_mass_, fire_inertia_);
  auto& v = p_.velocity_m_per_s;
  auto& w = p_.angular_velocity_rad_per_s;
  const auto& f = p_.force_n_per_m;
  const auto& tq = p_.torque_n;
  // (sums in a fixed order: the same bits for any thread count)
  const double power = ordered_sum<1>(n, threads, [&](long i) {
    return std::array<double, 1>{f[i].dot(v[i]) + tq[i] * w[i]};
  })[0];
  if (power > 0.0) {
    if (++fire_.positive_steps > fp.delay) {
      fire_.dt_factor = std::min(fire_.dt_factor * fp.dt_grow, fp.dt_max_factor);
      fire_.alpha *= fp.alpha_shrink;
    }
  } else {
    fire_.positive_steps = 0;
    fire_.dt_factor = std::max(fire_.dt_factor * fp.dt_shrink, fp.dt_min_factor);
    fire_.alpha = fp.alpha_start;
    ++fire_.resets;
  }
  dt_ = fire_.dt_factor * dt_contact_;
  const double dt = dt_;
  const auto [v2, f2] = ordered_sum<2>(n, threads, [&](long i) {
    const double m = fire_mass_[i], inertia = fire_inertia_[i];
    if (power > 0.0) {
      v[i] += (dt / m) * f[i];
      w[i] += (dt / inertia) * tq[i];
    } else {
      v[i] = (dt / m) * f[i];
      w[i] = (dt / inertia) * tq[i];
    }
    return std::array<double, 2>{m * v[i].squaredNorm() + inertia * w[i] * w[i],
                                 f[i].squaredNorm() / m + tq[i] * tq[i] / inertia};
  });
  const double mix = power > 0.0 && f2 > 0.0 ? fire_.alpha * std::sqrt(v2 / f2) : 0.0;
  const double keep = power > 0.0 ? 1.0 - fire_.alpha : 1.0;
  const double max_move = fp.max_move_fraction * thickness_m_;
#pragma omp parallel for num_threads(threads) schedule(static)
  for (long i = 0; i < n; ++i) {
    v[i] = keep * v[i] + (mix / fire_mass_[i]) * f[i];
    w[i] = keep * w[i] + (mix / fire_inertia_[i]) * tq[i];
    // No end moves more than max_move in the step.
    const double move = dt * (v[i].norm() + 0.5 * p_.length_m[i] * std::abs(w[i]));
    if (move > max_move) {
      v[i] *= max_move / move;
      w[i] *= max_move / move;
    }
  }
  const double stretch =
      control_ != HeightControl::fixed ? 1.0 + cell_.strain_rate_per_s * dt : 1.0;
  drift(dt, stretch, false);
  // With double_layer_max_interval above 1 the sources whose hold is not over keep their
  // shares, as under dynamics (docs/numerics.md, "Relaxation solver"); 1: every step.
  compute_forces(numerics_.double_layer_max_interval <= 1);
  long bad = -1;
#pragma omp parallel for num_threads(threads) schedule(static) reduction(max : bad)
  for (long i = 0; i < n; ++i) {
    if (!finite_state(i)) bad = std::max(bad, i);
  }
  ++step_;
  time_s_ += dt;
  // The static stress: FIRE's velocities are not a physical motion, so no kinetic part.
  finish_stress({0.0, 0.0, 0.0});
  if (control_ == HeightControl::stress_servo) {
    cell_.strain_rate_per_s = servo_.update(stress_.yy, dt);
  }
  check_divergence(bad);
}

bool World::finite_state(long i) const {
  return std::isfinite(p_.position_m[i].x()) && std::isfinite(p_.position_m[i].y()) &&
         std::isfinite(p_.velocity_m_per_s[i].x()) && std::isfinite(p_.velocity_m_per_s[i].y()) &&
         std::isfinite(p_.force_n_per_m[i].x()) && std::isfinite(p_.angle_rad[i]);
}

void World::compute_forces(bool evaluate_double_layer) {
  const int threads = std::max(1, numerics_.threads);
  const size_t n = p_.size();
  axes_.resize(n);
  if (candidates_build_ != neighbors_.builds) build_candidates();
  auto& pairs = neighbors_.pairs;
  const long npairs = static_cast<long>(contact_candidates_.size());
  const double law_range = pair_law_range_m();
  const long count = static_cast<long>(n);
  pair_force_.resize(npairs);
  // The pair laws in parallel, each pair's force kept; then summed in pair order, so the
  // forces and the virial are the same bits for any thread count (docs/numerics.md, "Threads").
#pragma omp parallel num_threads(threads)
  {
    // Axes once per platelet per step, not once per pair.
#pragma omp for schedule(static)
    for (long i = 0; i < count; ++i) axes_[i] = axis_of(p_.angle_rad[i]);
#pragma omp for schedule(static)
    for (long k = 0; k < npairs; ++k) {
      NeighborPair& pair = pairs[contact_candidates_[k]];
      const size_t i = pair.i, j = pair.j;
      PairForce& f = pair_force_[k].force;
      f = PairForce{};
      const Vec2 branch =
          minimum_image(p_.position_m[j] - p_.position_m[i], cell_.width_m, cell_.height_m);
      pair_force_[k].branch = branch;
      // Pairs listed for the double layer's longer reach, beyond every pair law's: nothing acts.
      const double reach = 0.5 * (p_.length_m[i] + p_.length_m[j]) + law_range;
      if (branch.squaredNorm() >= reach * reach) {
        pair.history = ContactHistory{};
        continue;
      }
      PairState s;
      s.a = {p_.position_m[i], axes_[i], 0.5 * p_.length_m[i]};
      s.b = {p_.position_m[i] + branch, axes_[j], 0.5 * p_.length_m[j]};
      s.velocity_a = p_.velocity_m_per_s[i];
      // The cell's affine velocity differs between a and the image of b.
      s.velocity_b = p_.velocity_m_per_s[j] + Vec2(0.0, cell_.strain_rate_per_s * branch.y());
      s.omega_a = p_.angular_velocity_rad_per_s[i];
      s.omega_b = p_.angular_velocity_rad_per_s[j];
      s.mass_a = p_.mass_kg_per_m[i];
      s.mass_b = p_.mass_kg_per_m[j];
      for (const auto& law : laws_) law->add(s, dt_, pair.history, f);
    }
  }
  // Each platelet's forces in candidate order, and the virial in blocks of candidates: the same
  // bits as summing pair by pair, for any thread count.
  p_.force_n_per_m.resize(n);
  p_.torque_n.resize(n);
  double overlap = 0.0;
#pragma omp parallel for num_threads(threads) schedule(static) reduction(max : overlap)
  for (long i = 0; i < count; ++i) {
    Vec2 f = Vec2::Zero();
    double t = 0.0;
    for (std::uint32_t e = incidence_offset_[i]; e < incidence_offset_[i + 1]; ++e) {
      const PairForce& pf = pair_force_[incidence_[e] >> 1].force;
      if (incidence_[e] & 1u) {
        f -= pf.force_on_a;
        t += pf.torque_b;
      } else {
        f += pf.force_on_a;
        t += pf.torque_a;
        overlap = std::max(overlap, pf.max_overlap_m);
      }
    }
    p_.force_n_per_m[i] = f;
    p_.torque_n[i] = t;
  }
  // Love-Weber: sum of f (on a) x (c_a - c_b), compression positive.
  const auto sums = ordered_sum<5>(npairs, threads, [&](long k) {
    const PairForce& f = pair_force_[k].force;
    const Vec2& b = pair_force_[k].branch;
    return std::array<double, 5>{-f.force_on_a.x() * b.x(), -f.force_on_a.y() * b.y(),
                                 -0.5 * (f.force_on_a.x() * b.y() + f.force_on_a.y() * b.x()),
                                 f.normal_force_n_per_m, f.contact_points > 0 ? 1.0 : 0.0};
  });
  virial_xx_ = sums[0];
  virial_yy_ = sums[1];
  virial_xy_ = sums[2];
  sum_normal_force_ = sums[3];
  max_overlap_m_ = overlap;
  const long contacts = std::lround(sums[4]);
  contact_virial_yy_ = virial_yy_;
  contacts_ = contacts;
  coordination_ = 2.0 * static_cast<double>(contacts) / static_cast<double>(n);
  // The double layer (docs/dem.md, "Double layer"): the sources due now, the others held.
  if (ddl_) {
    ddl_->update(double_layer_scene(), evaluate_double_layer, threads, double_layer_hold_rule());
    add_double_layer_to_forces(+1.0);
  }
  for (long i = 0; i < count; ++i) p_.force_n_per_m[i] += p_.external_force_n_per_m[i];
}

void World::add_double_layer_to_forces(double sign) {
  const auto& held = ddl_->held();
  const long count = static_cast<long>(p_.size());
  for (long i = 0; i < count; ++i) {
    p_.force_n_per_m[i] += sign * held.force[i];
    p_.torque_n[i] += sign * held.torque[i];
  }
  virial_xx_ += sign * held.virial_xx;
  virial_yy_ += sign * held.virial_yy;
  virial_xy_ += sign * held.virial_xy;
}

void World::refresh_double_layer() {
  // Every source evaluated at this state already (always so without holds): nothing to do.
  if (!ddl_ || ddl_->held().sources.size() != p_.size() || ddl_->held().force.size() != p_.size() ||
      ddl_->fresh(p_.size())) {
    return;
  }
  const long count = static_cast<long>(p_.size());
  if (axes_.size() != p_.size()) {
    axes_.resize(p_.size());
    for (long i = 0; i < count; ++i) axes_[i] = axis_of(p_.angle_rad[i]);
  }
  if (candidates_build_ != neighbors_.builds) build_candidates();
  // Take the held double layer out of the forces and the virial, and put the fresh one in.
  add_double_layer_to_forces(-1.0);
  ddl_->update(double_layer_scene(), true, numerics_.threads, double_layer_hold_rule());
  add_double_layer_to_forces(+1.0);
  observe();
  update_time_step();
}

double World::double_layer_energy_j_per_m() const {
  return ddl_ ? ddl_->energy_j_per_m(double_layer_scene()) : 0.0;
}

World::QuadratureError World::double_layer_quadrature_error(int reference_panels) const {
  QuadratureError q;
  if (!ddl_) return q;
  const DoubleLayer& model = ddl_->model();
  // The pair kernel's pieces rule is measured against itself at more points: a fixed panel
  // rule misses the forces of the cuts where a term stops (dem.md).
  const bool kernel_pieces = model.kernel_pieces();
  q.panels = kernel_pieces ? model.kernel_piece_points : model.panels;
  q.reference_panels = kernel_pieces ? model.kernel_reference_points() : reference_panels;
  const long n = static_cast<long>(p_.size());
  const DoubleLayerScene scene = double_layer_scene();
  std::vector<Vec2> f, f_ref;
  std::vector<double> t, t_ref;
  q.sigma_yy_pa = ddl_->evaluate_all(scene, q.panels, model.quadrature, numerics_.threads, f, t);
  q.reference_sigma_yy_pa = ddl_->evaluate_all(
      scene, q.reference_panels,
      kernel_pieces ? DoubleLayer::Quadrature::pieces : DoubleLayer::Quadrature::panels,
      numerics_.threads, f_ref, t_ref);
  double df2 = 0.0, dt2 = 0.0;
  for (long i = 0; i < n; ++i) {
    df2 += (f[i] - f_ref[i]).squaredNorm();
    dt2 += (t[i] - t_ref[i]) * (t[i] - t_ref[i]);
  }
  q.force_rms_error_n_per_m = n > 0 ? std::sqrt(df2 / static_cast<double>(n)) : 0.0;
  q.torque_rms_error_n = n > 0 ? std::sqrt(dt2 / static_cast<double>(n)) : 0.0;
  return q;
}

void World::observe() { finish_stress(kinetic_sum()); }

std::array<double, 3> World::kinetic_sum() const {
  return ordered_sum<3>(static_cast<long>(p_.size()), numerics_.threads, [&](long i) {
    const Vec2& v = p_.velocity_m_per_s[i];
    const double m = p_.mass_kg_per_m[i];
    return std::array<double, 3>{m * v.x() * v.x(), m * v.y() * v.y(), m * v.x() * v.y()};
  });
}

void World::finish_stress(const std::array<double, 3>& kinetic) {
  const double a = cell_.area_m2();
  stress_ = {(virial_xx_ + kinetic[0]) / a, (virial_yy_ + kinetic[1]) / a,
             (virial_xy_ + kinetic[2]) / a};
}

void World::check_divergence(long bad) const {
  if (bad >= 0) {
    throw DivergenceError(DivergenceError::Cause::non_finite_state,
                          fmt::format("step {}: platelet {} has a non-finite state; reduce "
                                      "time_step_factor or raise damping",
                                      step_, bad));
  }
  if (max_overlap_m_ > 0.5 * thickness_m_) {
    throw DivergenceError(
        DivergenceError::Cause::runaway_overlap,
        fmt::format("step {}: runaway overlap {:.3g} of the thickness (limit 0.5); "
                    "the contacts are too soft for the load or the step too long",
                    step_, max_overlap_m_ / thickness_m_));
  }
}

double World::potential_energy_j_per_m() const {
  // Elastic energy of the contact springs: 1/2 kn overlap^2 + 1/2 kt |spring|^2 per point.
  double e = 0.0;
  for (const auto& pair : neighbors_.pairs) {
    Segment a = p_.segment(pair.i), b = p_.segment(pair.j);
    b.center = a.center + minimum_image(b.center - a.center, cell_.width_m, cell_.height_m);
    const FacingRegion face = facing_region(a, b);
    auto add_point = [&](const Vec2& pa, const Vec2& pb, const Vec2& spring) {
      const double overlap = thickness_m_ - (pa - pb).norm();
      if (overlap > 0.0) {
        e += 0.5 * contact_.normal_stiffness_pa * overlap * overlap +
             0.5 * contact_.tangential_stiffness_pa * spring.squaredNorm();
      }
    };
    // The points the contact law chose at the last force evaluation (contact_force).
    std::array<ContactPoint, 2> points;
    const int n = contact_points(a, b, thickness_m_, pair.history.two_points && !face.empty(),
                                 face, points);
    for (int k = 0; k < n; ++k) {
      add_point(points[k].on_a, points[k].on_b, pair.history.spring_m[points[k].slot]);
    }
  }
  return e;
}

double World::void_ratio() const {
  double solid = 0.0;
  for (double l : p_.length_m) solid += l * thickness_m_;
  return (cell_.area_m2() - solid) / solid;
}

double World::unbalanced_force_ratio() const {
  // Mean unbalanced force on a platelet over the mean normal force of a contacting pair.
  if (contacts_ == 0) return 0.0;
  double unbalanced = 0.0;
  for (const auto& f : p_.force_n_per_m) unbalanced += f.norm();
  return (unbalanced / static_cast<double>(p_.size())) /
         (sum_normal_force_ / static_cast<double>(contacts_));
}

// ---- checkpoints ------------------------------------------------------------------------
namespace {
constexpr char kMagic[16] = "claydem-ckpt-v7";
// Older versions are still read: version 6 (before the motion rule of the holds) with every
// source due at the next step under that rule, version 5 (before FIRE) with FIRE at rest,
// version 3 (before the servo's stiffness estimate) with a fresh servo, versions 3 and 4
// (before multiple time steps) with the double layer evaluated at the next step.
constexpr char kMagicV6[16] = "claydem-ckpt-v6";
constexpr char kMagicV5[16] = "claydem-ckpt-v5";
constexpr char kMagicV4[16] = "claydem-ckpt-v4";
constexpr char kMagicV3[16] = "claydem-ckpt-v3";

using io::get;
using io::put;
using Writer = io::BinaryWriter;
using Reader = io::BinaryReader;
}  // namespace

// The one list of what a checkpoint holds, for writing and reading alike.
template <class Archive>
void World::serialize_state(Archive& ar, int version) {
  ar.value(step_);
  ar.value(time_s_);
  ar.value(dt_);
  ar.value(cell_);
  ar.value(control_);
  // The servo's first five fields, as version 3 wrote the whole struct; the rest below.
  ar.value(servo_.target_sigma_yy_pa);
  ar.value(servo_.proportional_per_s);
  ar.value(servo_.integral_per_s2);
  ar.value(servo_.max_strain_rate_per_s);
  ar.value(servo_.integral_error_s);
  ar.array(p_.position_m);
  ar.array(p_.angle_rad);
  ar.array(p_.length_m);
  ar.array(p_.velocity_m_per_s);
  ar.array(p_.angular_velocity_rad_per_s);
  ar.array(p_.force_n_per_m);
  ar.array(p_.torque_n);
  ar.array(p_.external_force_n_per_m);
  ar.array(p_.mass_kg_per_m);
  ar.array(p_.inertia_kg_m);
  ar.array(neighbors_.pairs);
  ar.array(neighbors_.reference_position_m);
  ar.array(neighbors_.reference_angle_rad);
  ar.value(neighbors_.reference_height_m);
  ar.value(neighbors_.range_m);
  ar.value(neighbors_.skin_m);
  ar.value(neighbors_.reach_x_m);
  ar.value(neighbors_.reach_y_m);
  ar.value(neighbors_.builds);
  ar.value(virial_xx_);
  ar.value(virial_yy_);
  ar.value(virial_xy_);
  ar.value(coordination_);
  ar.value(max_overlap_m_);
  ar.value(sum_normal_force_);
  ar.value(contacts_);
  ar.value(contact_virial_yy_);
  // The double layer's held evaluation (none without one: empty records).
  DoubleLayerField::Held none;
  DoubleLayerField::Held& held = ddl_ ? ddl_->held() : none;
  ar.value(held.virial_yy);
  ar.value(held.stiffness_over_mass);
  if (version >= 4) {
    ar.value(servo_.stiffness);
    ar.value(servo_.last_sigma_yy_pa);
    ar.value(servo_.last_strain);
  }
  if (version >= 5) {  // the held double layer (multiple time steps)
    held.serialize_holds(ar);
  }
  if (version >= 6) ar.value(fire_);
  if (version >= 7) held.serialize_motions(ar);
}

std::string World::checkpoint_bytes() const {
  std::ostringstream o(std::ios::binary);
  o.write(kMagic, sizeof kMagic);
  Writer writer{o};
  // serialize_state only reads the world when given a Writer.
  const_cast<World*>(this)->serialize_state(writer);
  std::ostringstream rng_text;
  rng_text << rng_;
  const std::string r = rng_text.str();
  put(o, static_cast<std::uint64_t>(r.size()));
  o.write(r.data(), static_cast<std::streamsize>(r.size()));
  return std::move(o).str();
}

void World::save_checkpoint(const std::string& path) const {
  io::write_file_atomic(path, checkpoint_bytes());
}

void World::load_checkpoint(const std::string& path) {
  load_checkpoint_bytes(io::read_file(path), path);
}

void World::load_checkpoint_bytes(const std::string& bytes, const std::string& name) {
  std::istringstream in(bytes, std::ios::binary);
  in.seekg(16);
  const int version = io::magic_version(
      bytes, {{kMagic, 7}, {kMagicV6, 6}, {kMagicV5, 5}, {kMagicV4, 4}, {kMagicV3, 3}});
  if (version == 0) {
    throw InputError(fmt::format("{}: not a claydem checkpoint (version 3 to 7)", name));
  }
  // Read into a copy and check it before anything of this world changes: a damaged file leaves
  // the world as it was.
  World loaded = *this;
  const size_t n = p_.size();
  try {
    Reader reader{in};
    loaded.servo_ = StressServo{};
    if (loaded.ddl_) loaded.ddl_->clear_held();  // versions 3 and 4: evaluated afresh
    loaded.fire_ = FireState{};                  // versions 3 to 5: FIRE starts at rest
    loaded.fire_.alpha = numerics_.fire.alpha_start;
    loaded.serialize_state(reader, version);
    std::uint64_t count = 0;
    get(in, count);
    if (!in || count > io::remaining_bytes(in)) throw InputError("bad generator state");
    std::string r(count, '\0');
    in.read(r.data(), static_cast<std::streamsize>(count));
    if (!in) throw InputError("truncated");
    std::istringstream rng_text(r);
    rng_text >> loaded.rng_;
    if (!rng_text) throw InputError("bad generator state");
    if (in.peek() != std::char_traits<char>::eof()) throw InputError("bytes after the end");
    loaded.check_loaded_state(n);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: damaged checkpoint ({}); start over with --fresh", name,
                                 e.what()));
  }
  *this = std::move(loaded);
  candidates_build_ = -1;  // rebuilt from the loaded list's reference state
  observe();
}

void World::check_loaded_state(size_t n) const {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw InputError(what);
  };
  const Platelets& p = p_;
  need(p.position_m.size() == n && p.angle_rad.size() == n && p.length_m.size() == n &&
           p.velocity_m_per_s.size() == n && p.angular_velocity_rad_per_s.size() == n &&
           p.force_n_per_m.size() == n && p.torque_n.size() == n &&
           p.external_force_n_per_m.size() == n && p.mass_kg_per_m.size() == n &&
           p.inertia_kg_m.size() == n,
       "its platelet count is not this case's");
  need(std::isfinite(cell_.width_m) && cell_.width_m > 0.0 && std::isfinite(cell_.height_m) &&
           cell_.height_m > 0.0,
       "bad cell size");
  need(std::isfinite(dt_) && dt_ > 0.0 && step_ >= 0, "bad step");
  for (size_t i = 0; i < n; ++i) {
    need(std::isfinite(p.position_m[i].x()) && std::isfinite(p.position_m[i].y()) &&
             std::isfinite(p.angle_rad[i]) && std::isfinite(p.velocity_m_per_s[i].x()) &&
             std::isfinite(p.velocity_m_per_s[i].y()) &&
             std::isfinite(p.angular_velocity_rad_per_s[i]),
         "a platelet's state is not finite");
    need(p.length_m[i] > 0.0 && p.mass_kg_per_m[i] > 0.0 && p.inertia_kg_m[i] > 0.0,
         "a platelet's length or mass is not positive");
  }
  for (const auto& pr : neighbors_.pairs) {
    need(pr.i < n && pr.j < n && pr.i != pr.j, "a neighbour pair names no platelet");
  }
  need(neighbors_.reference_position_m.empty() || (neighbors_.reference_position_m.size() == n &&
                                                   neighbors_.reference_angle_rad.size() == n),
       "bad neighbour list");
  need(std::isfinite(neighbors_.range_m) && neighbors_.range_m >= 0.0 &&
           std::isfinite(neighbors_.skin_m) && neighbors_.skin_m >= 0.0,
       "bad neighbour list reach");
  if (ddl_) {
    const auto& held = ddl_->held();
    need(held.sources.empty() || (held.sources.size() == n && held.shares.size() == n &&
                                  held.force.size() == n && held.torque.size() == n),
         "bad double-layer holds");
    for (const auto& list : held.shares) {
      for (const auto& share : list) need(share.target < n, "a double-layer share names no platelet");
    }
    need((held.places.empty() && held.motions.empty()) ||
             (held.places.size() == n && held.motions.size() == n),
         "bad double-layer motion records");
    for (const auto& list : held.places) {
      for (const auto& place : list) {
        need(place.target < n && std::isfinite(place.branch_m.x()) &&
                 std::isfinite(place.branch_m.y()) && std::isfinite(place.angle_rad),
             "a double-layer motion record names no platelet or is not finite");
      }
    }
    for (const auto& m : held.motions) {
      need(std::isfinite(m.angle_rad) && m.stiffness_n_per_m2 >= 0.0 &&
               m.measured_stiffness_n_per_m2 >= 0.0,
           "a double-layer motion record is not finite");
    }
  }
  need(static_cast<int>(control_) >= 0 && static_cast<int>(control_) <= 2, "bad height control");
}

}  // namespace claydem::dem
