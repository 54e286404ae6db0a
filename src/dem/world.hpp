#pragma once
// The DEM world and its time step (docs/dem.md, "The time step"). One step, in order:
//   1. half kick:   v += (F_d / m) dt/2           (F_d: force after damping)
//   2. drift:       x += v dt, theta += omega dt
//   3. cell:        H *= 1 + rate dt; positions follow affinely; wrap into the cell
//   4. neighbours:  rebuild the Verlet list if any end moved more than skin/2
//   5. forces:      every pair law on every listed pair (OpenMP, deterministic per thread count);
//                   each platelet's double layer every n-th step, n from its own stiffness,
//                   held in between (multiple time steps)
//   6. half kick:   v += (F_d / m) dt/2
//   7. observe:     stress from the virial plus kinetic part; the servo sets the next rate
//   8. check:       stop with a diagnostic on NaN or runaway overlap
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/cell.hpp"
#include "dem/contact.hpp"
#include "dem/double_layer.hpp"
#include "dem/double_layer_field.hpp"
#include "dem/neighbor.hpp"
#include "dem/platelets.hpp"

namespace claydem::dem {

// A law acting between the pairs of the neighbour list. Contact now; the double layer and van
// der Waals join through the same interface.
class PairLaw {
 public:
  virtual ~PairLaw() = default;
  virtual std::string name() const = 0;
  virtual double range_m() const = 0;  // largest segment distance at which it acts
  virtual void add(const PairState& s, double dt, ContactHistory& history,
                   PairForce& out) const = 0;
};

class ContactPairLaw final : public PairLaw {
 public:
  ContactPairLaw(ContactLaw law, double thickness_m) : law_(law), thickness_m_(thickness_m) {}
  std::string name() const override { return "contact"; }
  double range_m() const override { return thickness_m_; }
  void add(const PairState& s, double dt, ContactHistory& h, PairForce& out) const override {
    contact_force(law_, thickness_m_, dt, s, h, out);
  }
  const ContactLaw& law() const { return law_; }

 private:
  ContactLaw law_;
  double thickness_m_;
};

enum class Damping { none, viscous, local };

// How a step moves the platelets (docs/numerics.md, "Relaxation solver"). dynamics: velocity
// Verlet at the (uniformly scaled) masses with the configured damping, a physical trajectory.
// fire: FIRE 2.0 (Bitzek et al. 2006; Guenole et al. 2020) on per-platelet masses scaled to
// each platelet's own stiffness, a minimiser that only seeks the equilibrium.
enum class Solver { dynamics, fire };

// FIRE's masses (docs/numerics.md, "Relaxation solver"). stiffness: each platelet's mass scaled
// to its own double-layer stiffness, so that every one runs near its own stability limit.
// true_ratios: the true masses and inertias times one common factor, the least that keeps the
// stiffest platelet stable at FIRE's step: a platelet then accelerates as under dynamics.
enum class FireMasses { stiffness, true_ratios };

// FIRE 2.0's parameters (LAMMPS min_style fire's defaults, but dt_max: our dt0 is already half
// the stability limit of the stiffest mode, not a small MD step).
struct FireParams {
  int delay = 20;            // steps of P > 0 before dt grows
  double dt_grow = 1.1, dt_shrink = 0.5;
  double alpha_start = 0.25, alpha_shrink = 0.99;
  double dt_max_factor = 2.0;   // dt_max = this x dt0 (dt0: the contact law's stable step)
  double dt_min_factor = 0.02;
  double max_move_fraction = 0.1;  // largest move of a platelet's end in one step, over t
  FireMasses masses = FireMasses::stiffness;
};

struct Numerics {
  double time_step_factor = 0.5;  // dt = factor x the stability limit of the stiffest mode (eq. D3)
  double mass_scale = 1.0;        // multiplies every mass and inertia (reported in every log)
  Damping damping = Damping::none;
  double damping_coefficient = 0.0;  // viscous: 1/s; local (Cundall): alpha in [0, 1)
  double skin_fraction = 0.3;        // Verlet skin as a fraction of the thickness
  // ... while the double layer is on: its list reaches tens of thicknesses, and rebuilding it
  // (with the double layer's candidates) is what is left to pay between held evaluations.
  double double_layer_skin_fraction = 2.0;
  int threads = 1;
  // Leave out of the pair loop and of the double layer's candidates the listed neighbours that
  // cannot act before the next list rebuild (World::build_candidates). Off only to test that it
  // changes nothing.
  bool candidate_filter = true;
  // Multiple time steps (docs/numerics.md, "Multiple time steps"): each platelet's double
  // layer (its faces' samples) is evaluated every n steps and held in between, with n the
  // largest that keeps n dt within double_layer_hold_fraction of the stable step of its own
  // stiffness (time_step_factor x 2 / omega), and at most double_layer_max_interval.
  // 1: every step.
  int double_layer_max_interval = 1;
  double double_layer_hold_fraction = 0.25;  // n dt omega <= 0.25 with the default factor 0.5
  // Under FIRE within a stage (docs/numerics.md, "Holds under FIRE"): a source is held while
  // its estimated force error stays within this fraction of the stage's force tolerance (the
  // motion rule, in place of the time rule above). 0: the time rule under FIRE too.
  double double_layer_hold_force_fraction = 0.3;
  Solver solver = Solver::dynamics;
  FireParams fire;
};

struct StressTensor {
  double xx = 0.0, yy = 0.0, xy = 0.0;  // Pa, compression positive
};

class DivergenceError : public std::runtime_error {
 public:
  // What went wrong, so that a caller can say which settings act on it.
  enum class Cause { non_finite_state, runaway_overlap, cell_runaway };
  DivergenceError(Cause cause, const std::string& what) : std::runtime_error(what), cause(cause) {}
  Cause cause;
};

class World {
 public:
  World(Platelets platelets, PeriodicCell cell, double thickness_m, double density_kg_per_m3,
        ContactLaw contact, Numerics numerics);
  void add_law(std::shared_ptr<const PairLaw> law);
  // Replaces the contact law (stiffness scaled to a stage's stress, say); the contact time step
  // follows it. With refresh = false the forces, the time step and the neighbour list of the
  // current state are kept: for a state restored from a checkpoint taken with this very law
  // (a stage resumed mid-way), which then continues bit for bit.
  void set_contact_law(const ContactLaw& contact, bool refresh = true);
  const ContactLaw& contact_law() const { return contact_; }
  // Switches on the double layer; the time step then adapts to its stiffness every step.
  // refresh = false: as for set_contact_law.
  void set_double_layer(DoubleLayer ddl, bool refresh = true);
  // Evaluates the double layer now at the current positions, replacing the held one, with no
  // other side effect (a stage check then reads fresh forces and stress).
  void refresh_double_layer();
  // The longest hold of any platelet's double layer now (1 without multiple time steps), and
  // the platelet evaluations so far: steps x platelets / evaluations is the mean hold
  // (diagnostics and the benchmark).
  int double_layer_interval() const { return ddl_ ? ddl_->held().interval : 1; }
  long double_layer_evaluations() const { return ddl_ ? ddl_->held().evaluations : 0; }
  const DoubleLayer* double_layer() const { return ddl_ ? &ddl_->model() : nullptr; }
  const DoubleLayerField* double_layer_field() const { return ddl_ ? &*ddl_ : nullptr; }
  // Directed (platelet, candidate) entries the double layer tests each step (diagnostics).
  size_t double_layer_candidate_entries() const { return ddl_ ? ddl_->candidate_entries() : 0; }
  // Listed pairs the pair laws (contact) test each step (diagnostics).
  size_t contact_candidate_pairs() const { return contact_candidates_.size(); }
  // sigma_yy carried by mechanical contacts and by the double layer (Pa, compression positive).
  double contact_sigma_yy_pa() const { return contact_virial_yy_ / cell_.area_m2(); }
  double double_layer_sigma_yy_pa() const {
    return ddl_ ? ddl_->held().virial_yy / cell_.area_m2() : 0.0;
  }

  void set_height_control(HeightControl mode) { control_ = mode; }
  StressServo& servo() { return servo_; }
  // The force a stage is judged by (N/m: its largest mean unbalanced force); under FIRE the
  // holds keep their estimated errors within double_layer_hold_force_fraction of it. 0 (the
  // default, and outside stages): the time rule.
  void set_stage_force_tolerance(double force_n_per_m) {
    stage_force_tolerance_n_per_m_ = force_n_per_m;
  }
  void step();  // one step of the configured solver
  void run(long steps) {
    for (long k = 0; k < steps; ++k) step();
  }

  const Platelets& platelets() const { return p_; }
  Platelets& platelets() { return p_; }
  const PeriodicCell& cell() const { return cell_; }
  PeriodicCell& cell() { return cell_; }
  const NeighborList& neighbors() const { return neighbors_; }
  double time_step_s() const { return dt_; }
  void set_time_step_s(double dt) { dt_ = dt; }
  long step_count() const { return step_; }
  double time_s() const { return time_s_; }
  double thickness_m() const { return thickness_m_; }
  const Numerics& numerics() const { return numerics_; }
  const StressTensor& stress() const { return stress_; }
  // Contact potential energy (J/m) at the current positions.
  double potential_energy_j_per_m() const;
  // Double-layer energy (J/m) at the current positions: sum of w W V(h) over the samples.
  double double_layer_energy_j_per_m() const;
  // The double layer's quadrature error at the current positions: its forces, torques and
  // sigma_yy with the configured quadrature against `reference_panels` fixed panels
  // (docs/numerics.md, "Quadrature error"). Changes nothing; without a double layer, all zero.
  struct QuadratureError {
    int panels = 0, reference_panels = 0;
    double sigma_yy_pa = 0.0, reference_sigma_yy_pa = 0.0;  // the double layer's share
    // rms over the platelets of |F - F_ref| and |T - T_ref|. (Not relative to F_ref: at rest
    // a platelet's double-layer forces nearly cancel, so the callers scale by sigma L.)
    double force_rms_error_n_per_m = 0.0;
    double torque_rms_error_n = 0.0;
  };
  QuadratureError double_layer_quadrature_error(int reference_panels) const;
  double void_ratio() const;  // (cell area - sum L t) / sum L t
  double coordination() const { return coordination_; }
  double max_overlap_m() const { return max_overlap_m_; }
  // FIRE's state (checkpointed): its step over dt0, mixing factor, steps since the last reset,
  // and the resets so far.
  struct FireState {
    double dt_factor = 1.0, alpha = 0.25;
    long positive_steps = 0, resets = 0;
  };
  const FireState& fire_state() const { return fire_; }
  // Restarts FIRE from rest at dt0 (a new stage; the state and forces are kept).
  void reset_fire();
  // Mean unbalanced force per platelet over the mean contact normal force (0 without contacts).
  double unbalanced_force_ratio() const;
  long contact_count() const { return contacts_; }
  // Recomputes forces (and the stress) at the current state without moving anything.
  void refresh_forces();

  std::mt19937_64& rng() { return rng_; }
  // Everything, written to PATH.tmp and renamed: a kill at any moment leaves the last good one.
  void save_checkpoint(const std::string& path) const;  // atomically, with fsync
  void load_checkpoint(const std::string& path);
  // The checkpoint as bytes, and back (name: what errors call it). A damaged checkpoint (a bad
  // version, length, index or value) is an InputError that names it and leaves the world as
  // it was.
  std::string checkpoint_bytes() const;
  void load_checkpoint_bytes(const std::string& bytes, const std::string& name);

 private:
  // The pair laws and the double layer: of every source when `evaluate_double_layer`, else of
  // the sources whose hold is over, the others' held.
  void compute_forces(bool evaluate_double_layer = true);
  // Adds sign x the held double layer to the forces, torques and virial.
  void add_double_layer_to_forces(double sign);
  // The double layer's view of the current step, and its rule for holds.
  DoubleLayerScene double_layer_scene() const { return {p_, cell_, axes_, thickness_m_}; }
  DoubleLayerHoldRule double_layer_hold_rule() const;
  template <class Archive>
  void serialize_state(Archive& ar, int version = 7);  // everything a checkpoint holds
  void check_loaded_state(size_t platelets) const;  // a loaded checkpoint is consistent
  void update_time_step();
  void kick_one(long i, double half_dt);
  void step_dynamics();
  void step_fire();
  // x += dt v, theta += dt omega, the cell's affine stretch and the wrap; then the neighbour
  // list's rebuild if due.
  void drift(double dt, double stretch, bool kick_first);
  // The masses FIRE moves the platelets with: each platelet as heavy as keeps its own stiffness
  // (contact, as the lightest platelet's, plus its double layer) stable at dt0.
  void relaxation_masses(std::vector<double>& mass, std::vector<double>& inertia) const;
  std::array<double, 3> kinetic_sum() const;  // sum m v v (xx, yy, xy), in a fixed order
  void observe();
  void finish_stress(const std::array<double, 3>& kinetic);
  bool finite_state(long i) const;
  void check_divergence(long bad_platelet) const;  // bad_platelet < 0: none

  Platelets p_;
  PeriodicCell cell_;
  double thickness_m_, density_kg_per_m3_;
  Numerics numerics_;
  std::vector<std::shared_ptr<const PairLaw>> laws_;
  NeighborList neighbors_;
  HeightControl control_ = HeightControl::fixed;
  StressServo servo_;
  double stage_force_tolerance_n_per_m_ = 0.0;
  ContactLaw contact_;
  std::optional<DoubleLayerField> ddl_;
  double dt_contact_ = 0.0, min_mass_ = 0.0, min_inertia_ = 0.0, max_length_ = 0.0;
  double contact_virial_yy_ = 0.0;
  std::vector<std::uint32_t> contact_candidates_;  // indices into the neighbour list's pairs
  long candidates_build_ = -1;
  double pair_law_range_m() const;  // the largest range of the pair laws (contact and added)
  void build_candidates();
  std::mt19937_64 rng_;
  double dt_ = 0.0;
  long step_ = 0;
  double time_s_ = 0.0;
  StressTensor stress_;
  double virial_xx_ = 0, virial_yy_ = 0, virial_xy_ = 0;
  double coordination_ = 0.0, max_overlap_m_ = 0.0, sum_normal_force_ = 0.0;
  long contacts_ = 0;
  FireState fire_;
  std::vector<double> fire_mass_, fire_inertia_;  // scratch of step_fire
  std::vector<Vec2> axes_;  // unit axis of each platelet at the current step
  // Each contact candidate's force this step (and its branch), summed in pair order.
  struct PairRecord {
    PairForce force;
    Vec2 branch;
  };
  std::vector<PairRecord> pair_force_;
  std::vector<std::uint32_t> incidence_offset_, incidence_;  // each platelet's candidates
};

}  // namespace claydem::dem
