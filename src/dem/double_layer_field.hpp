#pragma once
// The double layer of an assembly (docs/dem.md, "Double layer"; docs/numerics.md, "Multiple
// time steps"). DoubleLayerField owns everything the double layer needs between steps: its
// model (DoubleLayer, with the gap-energy table), each platelet's candidates, and the held
// evaluation of each source platelet. The world hands it the state of a step and reads back
// forces, torques, the virial and the stiffness; it knows nothing of the world. So a corrected
// pair model replaces evaluate_source() and nothing else.
//
// One source a is the set of samples on a's two faces: rays along a's normals, each finding the
// chain of platelets it meets (nearest first, shielding those behind), the gap energy w W V(h)
// of each hit and its exact gradient. A source's shares (its force and torque on a and on each
// platelet it hits) are kept, so that a source held for several steps adds the same forces.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "dem/cell.hpp"
#include "dem/double_layer.hpp"
#include "dem/neighbor.hpp"
#include "dem/platelets.hpp"

namespace claydem::dem {

// What one evaluation reads: the state of the step. axes[i] is the unit axis of platelet i.
// Where b's axis, out to `reach` from its centre, lies with respect to a (centre c_a, axis
// u_a, normal n_a, length l_a), with c_b the image nearest c_a: d1 and d2, the distances of
// its two ends from a's axis along n_a, and [s_lo, s_hi], the span of a's axis it covers (empty
// when s_lo > s_hi).
struct FacingSpan {
  double d1, d2, s_lo, s_hi;
};
inline FacingSpan facing_span(const Vec2& ca, const Vec2& ua, const Vec2& na, double la,
                              const Vec2& cb, const Vec2& ub, double reach) {
  const Vec2 e1 = cb - reach * ub - ca, e2 = cb + reach * ub - ca;
  return {e1.dot(na), e2.dot(na), std::max(-0.5 * la, std::min(e1.dot(ua), e2.dot(ua))),
          std::min(0.5 * la, std::max(e1.dot(ua), e2.dot(ua)))};
}

struct DoubleLayerScene {
  const Platelets& platelets;
  const PeriodicCell& cell;
  const std::vector<Vec2>& axes;
  double thickness_m;
};

// The stable step of a double-layer stiffness over mass (eq. D3 with the rotation of the longest
// platelet folded in): time_step_factor x 2 / omega. HUGE_VAL for none.
struct DoubleLayerStepRule {
  double time_step_factor = 0.5;
  double max_length_m = 0.0, min_mass_kg_per_m = 0.0, min_inertia_kg_m = 0.0;
  double step_s(double stiffness_over_mass) const;
};

// How long a source may be held (multiple time steps): n steps with n dt within hold_fraction
// of the stable step of its own stiffness, at most max_interval (1: every step).
struct DoubleLayerHoldRule {
  DoubleLayerStepRule step;
  double contact_step_s = 0.0;  // the step never exceeds the contact law's
  int max_interval = 1;
  double hold_fraction = 0.25;
  // The motion rule (docs/numerics.md, "Holds under FIRE"): with a force tolerance (N/m), a
  // source is held while its stiffness times the largest relative motion since its evaluation
  // (of it against each platelet its shares act on) stays within it, and for at most
  // max_interval steps; the time rule above is then off. 0: the time rule.
  double force_tolerance_n_per_m = 0.0;
};

class DoubleLayerField {
 public:
  explicit DoubleLayerField(DoubleLayer model);
  // A new model (another cutoff, say): the held evaluation and the candidates stay until the
  // next update and build_candidates (the candidates do not depend on the cutoff).
  void set_model(DoubleLayer model);
  const DoubleLayer& model() const { return model_; }

  // The candidates of each platelet: its listed neighbours, less those that provably can
  // neither face it nor come within the window's inclination before the list is rebuilt.
  // filter = false keeps every listed neighbour (only to test that the filter changes nothing).
  void build_candidates(const Platelets& p, const PeriodicCell& cell, const NeighborList& list,
                        bool filter);
  size_t candidate_entries() const { return adjacency_.size(); }

  // Evaluates the sources whose hold is over (every source with all = true, or when the
  // number of platelets changed) and sums every source's shares. Deterministic for a thread
  // count: each source is evaluated alone and the sum runs in source order.
  void update(const DoubleLayerScene& scene, bool all, int threads, const DoubleLayerHoldRule& hold);
  // Every source evaluated at the current state (none held past its evaluation).
  bool fresh(size_t platelets) const;
  // Forgets the held evaluation (the next update evaluates every source); the counters and the
  // two sums a version-4 checkpoint also stored stay.
  void clear_held();

  // The held evaluation: plain records, as a checkpoint stores them.
  struct Share {
    Vec2 force;
    double torque;
    std::uint64_t target;
  };
  struct Source {
    double vxx = 0.0, vyy = 0.0, vxy = 0.0, stiffness_over_mass = 0.0;
    int interval = 1, age = 0;  // age: steps since the evaluation
  };
  struct Held {
    std::vector<std::vector<Share>> shares;  // per source
    std::vector<Source> sources;
    std::vector<Vec2> force;  // the shares summed per platelet
    std::vector<double> torque;
    double virial_xx = 0.0, virial_yy = 0.0, virial_xy = 0.0, stiffness_over_mass = 0.0;
    int interval = 1;       // the longest hold of any source now
    long evaluations = 0;   // source evaluations so far
    // The motion rule's record of each source at its evaluation: where each platelet its
    // shares act on then was (relative to the source, minimum image), the source's own angle,
    // and the stiffness its motion is weighed with: the larger of the evaluation's own and
    // the one its last refresh measured (the change of its shares over the motion). Empty
    // under the time rule.
    struct Place {
      Vec2 branch_m;
      double angle_rad;
      std::uint64_t target;
    };
    struct Motion {
      double angle_rad = 0.0;
      double stiffness_n_per_m2 = 0.0, measured_stiffness_n_per_m2 = 0.0;
    };
    std::vector<std::vector<Place>> places;  // per source
    std::vector<Motion> motions;
    // What checkpoint version 5 added (the world writes virial_yy and stiffness_over_mass
    // earlier, where versions 3 and 4 had them; World::serialize_state).
    template <class Archive>
    void serialize_holds(Archive& ar) {
      ar.sequence(shares, [&](std::vector<Share>& s) { ar.array(s); });
      ar.array(sources);
      ar.array(force);
      ar.array(torque);
      ar.value(virial_xx);
      ar.value(virial_xy);
      ar.value(interval);
      ar.value(evaluations);
    }
    // What checkpoint version 7 added.
    template <class Archive>
    void serialize_motions(Archive& ar) {
      ar.sequence(places, [&](std::vector<Place>& s) { ar.array(s); });
      ar.array(motions);
    }
  };
  const Held& held() const { return held_; }
  Held& held() { return held_; }

  // The energy w W V(h) summed over every sample at the scene's state (J/m).
  double energy_j_per_m(const DoubleLayerScene& scene) const;
  // Per-platelet forces and torques, and sigma_yy (Pa), of every source evaluated afresh with
  // the given rule (the held evaluation is untouched).
  // (For the pair kernel's pieces rule, `panels` is its points per piece.)
  double evaluate_all(const DoubleLayerScene& scene, int panels, DoubleLayer::Quadrature rule,
                      int threads, std::vector<Vec2>& force, std::vector<double>& torque) const;

 private:
  // Source a's samples: adds their forces and torques into force/torque (on a and on the
  // platelets a's rays hit), their virial into v**, and returns the stiffness over a's mass.
  // With energy, also adds their energy there.
  double evaluate_source(const DoubleLayerScene& scene, long a, int panels,
                         DoubleLayer::Quadrature quadrature, std::vector<Vec2>& force,
                         std::vector<double>& torque, double& vxx, double& vyy, double& vxy,
                         double* energy = nullptr) const;

  // Source a's shares, taken out of the zeroed scratch it was evaluated into (which is zeroed
  // again).
  void take_shares(std::uint32_t a, std::vector<Vec2>& force, std::vector<double>& torque,
                   std::vector<Share>& out) const;

  // The motion rule: source a's largest relative motion since its evaluation (m), and the
  // change between two evaluations of a source's shares (N/m).
  double motion_since_evaluation(const DoubleLayerScene& scene, size_t a) const;
  static double share_change_n_per_m(const std::vector<Share>& before,
                                     const std::vector<Share>& after);

  // The kernel's fringe: as given, or the kernel's range.
  double kernel_fringe_m() const;
  // What evaluate_source's `panels` means for the model: panels per face, or, for the pair
  // kernel's pieces rule, Gauss points per piece.
  int rule_points() const {
    return model_.kernel_pieces() ? model_.kernel_piece_points : model_.panels;
  }
  // evaluate_source for the pair kernel (dem/double_layer_kernel.cpp).
  double evaluate_kernel(const DoubleLayerScene& scene, long a, int panels,
                         DoubleLayer::Quadrature quadrature, std::vector<Vec2>& force,
                         std::vector<double>& torque, double& vxx, double& vyy, double& vxy,
                         double* energy) const;

  DoubleLayer model_;
  std::vector<std::uint32_t> adjacency_offset_, adjacency_;  // candidates of each platelet
  Held held_;
  std::vector<std::uint32_t> due_;
  std::vector<double> moved_m_;  // each source's motion since its evaluation (motion rule)
  std::vector<std::vector<Share>> thread_shares_;
  // Per-thread scratch (each source is evaluated into zeros and taken out).
  std::vector<std::vector<Vec2>> thread_force_;
  std::vector<std::vector<double>> thread_torque_;
};

}  // namespace claydem::dem
