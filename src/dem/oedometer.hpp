#pragma once
// One-dimensional compression through stress stages (docs/dem.md, "Oedometer"). Each stage
// sets the servo's target sigma_v and runs until it is converged (docs/numerics.md, "When a
// stage is done"), or until its step budget is spent, in which case the stage is reported as
// NOT converged. Converged means the servo is within tolerance and, with the kinetic criterion
// (damped dynamics), the mean unbalanced force is small and the kinetic energy negligible;
// with the balance criterion (FIRE), the mean unbalanced force and torque are small, no
// platelet's force exceeds ten times that, and the void ratio has stopped drifting.
#include <functional>
#include <vector>

#include "dem/world.hpp"

namespace claydem::dem {

struct StageControl {
  enum class Criterion { kinetic, balance };
  Criterion criterion = Criterion::kinetic;
  double servo_tolerance = 0.01;             // |sigma_yy / target - 1|
  double max_unbalanced_force_ratio = 1e-3;  // mean |F_i| / (target x mean L)
  double max_kinetic_energy_ratio = 1e-9;    // kinetic: kinetic energy / (target x cell area)
  // balance: also mean |T_i| / (target x mean L^2) below max_unbalanced_force_ratio, the largest
  // |F_i| / (target x mean L) below 10 x it, and |e - e(drift_window steps ago)| / e below this.
  double max_void_ratio_drift = 1e-4;
  long drift_window = 1000;
  long max_steps = 200000;
  long min_steps = 1000;
  long check_every = 200;
  // Loading rate: the servo's largest strain rate is inertial_number x sqrt(sigma_v / rho_s) /
  // mean L, with the true (unscaled) solid density, reached at servo_band relative stress error.
  // Halving it, or the mass scale, shows whether the loading is quasi-static.
  double inertial_number = 1e-3;
  double servo_band = 0.05;
  double solid_density_kg_per_m3 = 2750.0;
  // Contact stiffness kn = this x sigma_v per stage (kt keeps its ratio to kn); 0 keeps the law.
  // Overlaps stay near (L / t) / ratio of the thickness at every stage.
  double contact_stiffness_to_stress = 0.0;
  // kt / kn with it (0: the law's own ratio; given, a restarted run need not recover it from
  // the previous stage's law to the last bit).
  double contact_tangential_to_normal = 0.0;
  // Double layer: drop pairs whose pressure is below this fraction of the stage's target.
  double cutoff_pressure_fraction = 1e-3;
  // Panels per face of the reference of each stage's quadrature-error estimate; 0: the rule's
  // own (quadrature_reference_panels below).
  int quadrature_reference_panels = 0;
};

struct StageRecord {
  int stage = 0;
  double target_pa = 0.0;
  double sigma_v_pa = 0.0, sigma_h_pa = 0.0;
  // The coefficient of lateral stress at rest, sigma_h / sigma_v.
  double k0() const { return sigma_h_pa / sigma_v_pa; }
  double void_ratio = 0.0, coordination = 0.0;
  double order_parameter = 0.0, principal_angle_rad = 0.0;  // fabric of the axes
  double contact_share = 0.0;  // fraction of sigma_v carried by mechanical contacts
  double cutoff_half_gap_m = 0.0, cutoff_pressure_pa = 0.0;
  std::vector<double> face_gaps_m;  // surface gaps of near-parallel facing neighbours
  bool converged = false;
  bool interrupted = false;  // stopped by the caller's stop test
  long steps = 0;
  long double_layer_evaluations = 0;  // with multiple time steps, fewer than steps
  double unbalanced_force_ratio = 0.0, kinetic_energy_ratio = 0.0;
  double unbalanced_torque_ratio = 0.0, max_force_ratio = 0.0;  // see StageControl
  double void_ratio_drift = 0.0;  // |de| / e over the last drift window (NaN before one)
  // Where the drift window now running began (balance criterion; a resumed stage needs it).
  long window_start_step = 0;
  double window_start_void_ratio = 0.0;
  // The double layer's quadrature error at the stage's end, against a reference with
  // quadrature_reference_panels (docs/numerics.md, "Quadrature error"): the error of its
  // sigma_yy over the target; the rms errors of its forces and torques on the platelets over
  // target x mean L and target x mean L^2 (the scale of the unbalanced-force ratio).
  int quadrature_reference_panels = 0;  // 0: no double layer
  double quadrature_stress_error = 0.0;
  double quadrature_force_error = 0.0, quadrature_torque_error = 0.0;
  // What the cutoff cost at the stage's end: the change of the double layer's sigma_yy, over
  // the target, when it is cut where Pi falls to cutoff_reference_pressure_pa instead: a tenth
  // of the stage's cutoff pressure, or as far as the periodic cell allows (see
  // cutoff_stress_error). NaN where the cell allows no wider cutoff; 0 without a double layer.
  double cutoff_stress_error = 0.0;
  double cutoff_reference_pressure_pa = 0.0;
};

// Where a double layer's law falls to pressure_pa (the cutoff half-gap): at most 10 um, at
// least the floor; with van der Waals, where |Pi| falls to it for good.
double cut_half_gap_m(const pb::PressureLaw& law, double floor_half_gap_m, double pressure_pa);

// Attraction (van der Waals; docs/numerics.md, "Attraction"): the normal contact stiffness that
// holds the deepest pull of the double layer's law, |Pi_min| on [floor, cutoff], with overlaps
// of at most a tenth of the thickness when a face of the longest platelet presses on two
// contact points: kn = 5 |Pi_min| L_max / t. 0 where the law never attracts. run_stage raises
// the stage's stiffness to it.
double attraction_contact_stiffness_pa(const DoubleLayer& ddl, double max_length_m,
                                       double thickness_m);

// The reference of a stage's quadrature-error estimate: for panels, 16 times as many and at
// least 256 (converged to about 1 % in the forces of the random assemblies measured); for the
// pieces, 4096 panels, whose error is below theirs (docs/numerics.md, "Quadrature error").
int quadrature_reference_panels(const DoubleLayer& ddl);

// The world's quadrature error at its current state, scaled as a StageRecord holds it: the
// stress error over sigma_pa, the force and torque errors over sigma_pa L and sigma_pa L^2 with
// L the platelets' mean length.
struct ScaledQuadratureError {
  double stress = 0.0, force = 0.0, torque = 0.0;
};
ScaledQuadratureError scaled_quadrature_error(const World& w, int reference_panels,
                                              double sigma_pa);

// The double layer's sigma_yy at w's state when cut where Pi falls to wider_pressure_pa, or at
// the widest half-gap the periodic cell allows (its list's reach below half the cell) if that
// is nearer, less its sigma_yy at w's own cutoff, over sigma_pa: what dropping the gaps between
// the two cost. Evaluated on a copy of w (w is unchanged). With the pressure at the wider
// cutoff; both NaN when the cell allows no wider cutoff (or wider_pressure_pa asks for none);
// 0 without a double layer.
struct CutoffCost {
  double stress_error = 0.0, reference_pressure_pa = 0.0;
};
CutoffCost cutoff_stress_error(const World& w, double wider_pressure_pa, double sigma_pa);

// Called every check_every steps with the stage so far, while the stage has steps left (not
// at its budget); returning true stops the stage (recorded as interrupted, not converged).
using StageMonitor = std::function<bool(const World&, const StageRecord&)>;

// Where a stage interrupted mid-way stands (from the record the monitor last saw): its steps so
// far and the double-layer evaluations they made. Zero: the stage starts.
struct StageResume {
  long steps = 0;
  long double_layer_evaluations = 0;
  long window_start_step = 0;  // the drift window of the balance criterion
  double window_start_void_ratio = 0.0;
  double void_ratio_drift = 0.0;
};
// Where the stage of a record the monitor saw stands.
inline StageResume resume_point(const StageRecord& r) {
  return {r.steps, r.double_layer_evaluations, r.window_start_step, r.window_start_void_ratio,
          r.void_ratio_drift};
}

// Runs one stage; with a double layer, re-cuts it for this stage's target. With `resume` the
// world must be the checkpoint taken where the monitor saw that record: the stage then goes on
// exactly as it would have without the interruption (same steps, same bits).
StageRecord run_stage(World& world, int index, double target_pa, const StageControl& control,
                      const StageMonitor& monitor = {}, const StageResume& resume = {});

// The surface gaps of face-to-face neighbours: the pairs of the list that are near-parallel
// (|sin| of their angle at most max_sin), face each other (their facing region is not empty)
// and see each other: along the facing region, at the middles of `rays` equal parts of it, a
// ray from a's axis along its normal toward b meets b's axis before that of any other listed
// neighbour of a, at half of the points or more. One gap per such pair: the distance of the
// facing region's middle on a's axis from b's line, less the thickness. Pairs beyond the
// list's reach (the largest pair-law range plus the skin) are not seen.
std::vector<double> face_gaps_m(const Platelets& p, const PeriodicCell& cell, double thickness_m,
                                const std::vector<NeighborPair>& pairs, double max_sin = 0.1,
                                int rays = 8);

// Fabric: S = |<exp(2 i theta)>| and the principal direction (1/2) arg <exp(2 i theta)>.
void orientation_fabric(const Platelets& p, double& order, double& angle_rad);

}  // namespace claydem::dem
