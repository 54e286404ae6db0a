#pragma once
// Mechanical contact between platelets of thickness t (2D spherocylinders): a linear normal
// spring with a dashpot, and a Cundall-Strack tangential spring with Coulomb friction
// (docs/dem.md, "Contact"). Law parameters live here; the per-contact history (the tangential
// springs) lives in the neighbour list, because a checkpoint must save it.
#include <array>
#include <cstdint>

#include "dem/geometry.hpp"

namespace claydem::dem {

struct ContactLaw {
  double normal_stiffness_pa = 1e9;  // force per depth per overlap: (N/m) / m
  double tangential_stiffness_pa = 5e8;
  double damping_ratio = 0.0;  // of the normal dashpot, 0 .. 1
  double friction = 0.3;       // Coulomb coefficient
  // Below this |sin| of the angle between two overlapping platelets, the contact is carried by
  // two points at the ends of the facing region (no spurious torque on a face-to-face stack).
  // A pair carried so stays so up to twice this |sin| (hysteresis): a pair resting at the
  // threshold would otherwise switch at every step, and its force with it, and never settle.
  double parallel_sine = 0.02;
};

// History of one pair: up to two contact points, each with its tangential spring (m).
// Checkpoints write it as raw bytes, so its padding is an explicit, zeroed member: bytes
// the compiler leaves uninitialised would make two equal states write different files.
struct ContactHistory {
  std::array<Vec2, 2> spring_m{Vec2::Zero(), Vec2::Zero()};
  std::array<bool, 2> active{false, false};
  std::uint8_t two_points = 0;  // carried by two points at the last step (see parallel_sine)
  std::array<std::uint8_t, 13> unused{};
};
static_assert(sizeof(ContactHistory) == 2 * sizeof(Vec2) + 2 + 14, "ContactHistory has padding");

// The kinematics of a pair, with b already moved to the periodic image nearest a.
struct PairState {
  Segment a, b;
  Vec2 velocity_a, velocity_b;  // including the affine part of the cell at each centre
  double omega_a = 0.0, omega_b = 0.0;
  double mass_a = 0.0, mass_b = 0.0;
};

// What a pair law contributes: force on a (b gets the opposite), torques about each centre.
struct PairForce {
  Vec2 force_on_a = Vec2::Zero();
  double torque_a = 0.0, torque_b = 0.0;
  int contact_points = 0;
  double normal_force_n_per_m = 0.0;  // sum over points, for fabric and load-share output
  double max_overlap_m = 0.0;
  void add(const Vec2& f_on_a, const Vec2& point, const PairState& s) {
    force_on_a += f_on_a;
    torque_a += cross(point - s.a.center, f_on_a);
    torque_b -= cross(point - s.b.center, f_on_a);
  }
};

// The points that carry a pair's contact: with two_points (a near-parallel, overlapping pair;
// see parallel_sine), one at each end of the facing region, in history slots 0 and 1; else the
// closest points of the two mid-lines, in slot 0. `touching` is whether the point is closer
// than t. contact_force applies them; World::potential_energy_j_per_m sums their springs.
struct ContactPoint {
  Vec2 on_a, on_b;
  int slot = 0;
  bool touching = false;
};
int contact_points(const Segment& a, const Segment& b, double thickness_m, bool two_points,
                   const FacingRegion& face, std::array<ContactPoint, 2>& points);

// Computes the contact force of a pair for a step dt, updating its tangential springs.
// thickness_m is the platelet thickness t (contact when the segment distance is below t).
void contact_force(const ContactLaw& law, double thickness_m, double dt, const PairState& s,
                   ContactHistory& history, PairForce& out);

// The step at which velocity Verlet stays stable on the stiffest mode of a platelet (docs/dem.md,
// eq. D3): omega^2 = 12 stiffness x coupling, where coupling carries the rotation an end point
// adds to the translation; with a dashpot of damping ratio z, omega dt < 2 (sqrt(1 + z^2) - z).
// factor (at most 1) is the margin. The contact law and the double layer both take it.
double stable_time_step_s(double stiffness, double coupling, double damping_ratio, double factor);

// Critical-time-step estimate for the law on the lightest platelet (docs/dem.md, eq. D3).
double contact_time_step_s(const ContactLaw& law, double min_mass_kg_per_m, double min_inertia_kg_m,
                           double max_length_m, double safety);

}  // namespace claydem::dem
