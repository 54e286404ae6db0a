#pragma once
// Two finite platelets in an electrolyte: the nonlinear Poisson-Boltzmann equation in 2D, by
// P1 finite elements on a graded Delaunay mesh, and the force and torque on each platelet from
// the shape derivative of the discrete free energy (docs/pb.md, "Finite platelets").
//
// Geometry (the contract of `claydem pb pair`): platelet A is centred at the origin and lies
// along x; platelet B has the same length and thickness, its centre at (offset, center distance),
// rotated anticlockwise by the angle about its centre. Both are rectangles with charged basal
// faces and uncharged ends; the field does not enter them. More platelets of the same size may
// be placed beside the pair (a third one, to check how the DEM's pair force is shielded).
//
// Reduced variables as in the 1D solve (plate_pair.hpp): phi = e psi / k_B T, lengths in 1/K.
// The discrete problem minimises the convex functional (eq. F1)
//   J(phi) = sum_T [ A/2 |grad phi|^2 + A/3 sum_v g(phi_v) ] - s sum_basal int phi ds
//            + 1/2 int_box phi^2 ds,
// g(phi) = sum_i w_i (exp(-z_i phi) - 1 + z_i phi), with the surface term for constant charge
// and phi = y_s held on the basal faces for constant potential; the Robin term is the exact
// far field of a decaying linear potential on the outer box. The grand potential is
// -eps (k_B T/e)^2 J_min per unit depth, so the force on a platelet is +dJ_min/dX (eq. F3).
#include <array>
#include <vector>

#include "pb/delaunay.hpp"
#include "pb/electrolyte.hpp"
#include "pb/plate_pair.hpp"
#include "pb/surface.hpp"

namespace claydem::pb {

struct PairGeometry {
  double length_m = 0.0, thickness_m = 0.0;
  double offset_m = 0.0, center_distance_m = 0.0, angle_rad = 0.0;
};

// A further platelet beside A and B: its centre (x, y) and its anticlockwise angle, in A's
// frame as B's.
struct Placement {
  double x_m = 0.0, y_m = 0.0, angle_rad = 0.0;
};
// Every platelet's placement: A at the origin, B from the geometry, then `more`.
std::vector<Placement> placements(const PairGeometry& geometry,
                                  const std::vector<Placement>& more);

struct PairMeshOptions {
  double refinement = 1.0;        // multiplies every element size
  double margin_debye = 8.0;      // from either platelet to the outer box
  double grading = 0.25;          // element size grows by this times the distance
  double far_size_debye = 0.4;    // element size far from the platelets
  double surface_size_debye = 0.04;  // at the faces, before the refinement (at most)
};

// A platelet in reduced coordinates: a rectangle of half-length l and half-thickness tau.
struct Rect {
  Point2 c;
  double ux = 1.0, uy = 0.0;  // axis; the normal is (-uy, ux)
  double half_length = 0.0, half_thickness = 0.0;
  double distance(const Point2& p) const;  // 0 inside
  bool contains(const Point2& p) const;
  Point2 corner(int k) const;  // anticlockwise from (-l, -tau)
};

class FinitePairField;

// The problem of one pair, reduced; its mesh at any refinement.
class FinitePairProblem {
 public:
  // Throws InputError for a non-positive length or thickness, platelets that overlap or come
  // too close, or a fluid or surface outside what the 1D module verifies. `more`: platelets
  // beside A and B (C, D, ...), of their length and thickness.
  FinitePairProblem(const Fluid& fluid, const Surface& surface, const PairGeometry& geometry,
                    const std::vector<Placement>& more = {});
  const ReducedProblem& reduced() const { return reduced_; }
  const std::vector<Rect>& rects() const { return rects_; }
  double kappa_per_m() const { return kappa_per_m_; }
  // eps (k_B T/e)^2: J to J per metre of depth (times K for a force, alone for a torque).
  double energy_scale_j_per_m() const { return energy_scale_; }
  double thermal_voltage_v() const { return thermal_voltage_v_; }
  // The closest approach of two platelets' surfaces, in 1/K.
  double min_gap() const { return min_gap_; }
  // The distance from p to the nearest platelet other than `skip` (-1: any), in 1/K.
  double nearest_distance(const Point2& p, int skip = -1) const;
  // Signed reduced surface charge s (dphi/dn into the solid), or the surface potential.
  double surface_value() const { return surface_value_; }
  FinitePairField solve(const PairMeshOptions& options) const;

 private:
  ReducedProblem reduced_;
  std::vector<Rect> rects_;
  double kappa_per_m_ = 0.0, energy_scale_ = 0.0, thermal_voltage_v_ = 0.0, min_gap_ = 0.0;
  double surface_value_ = 0.0;
};

// Forces per unit depth on one platelet; torque about its centre, anticlockwise positive.
struct PairForces {
  double fx_n_per_m = 0.0, fy_n_per_m = 0.0, torque_n = 0.0;
};

// One mesh and the solution on it.
class FinitePairField {
 public:
  struct Segment {
    int a, b;      // node indices, the fluid on the left of a -> b
    int platelet;  // 0 (A), 1 (B), 2 (C), ...; -1 for the outer box
    bool basal;
  };
  const std::vector<Point2>& nodes() const { return nodes_; }
  const std::vector<std::array<int, 3>>& triangles() const { return tris_; }
  const std::vector<Segment>& segments() const { return segments_; }
  const std::vector<double>& phi() const { return phi_; }
  int newton_iterations() const { return newton_iterations_; }

  double energy() const;  // J(phi), eq. F1
  // dJ/d epsilon under nodes x -> x + epsilon theta at fixed nodal phi: the exact derivative of
  // the discrete minimum where theta vanishes on the outer box (eq. F2).
  double shape_derivative(const std::vector<Point2>& theta) const;
  // The motion field of a rigid motion of platelet `body` (component 0: x, 1: y, 2: rotation
  // about its centre), blended to zero at the other platelets (d_o: the distance to the
  // nearest) and the box by contour k (0..2), eq. F4.
  std::vector<Point2> motion_field(int body, int component, int contour) const;
  static constexpr int contours = 3;
  // The force and torque on `body` (SI) through contour k.
  PairForces forces(int body, int contour) const;
  // Moves the nodes by epsilon theta and solves again from the present phi.
  void move_nodes(const std::vector<Point2>& theta, double epsilon);
  // The potential (reduced) and the yy stress (reduced pressure, osmotic plus Maxwell) at a
  // point of the fluid: p_yy = g(phi) + (phi_x^2 - phi_y^2)/2, with the gradient averaged
  // over the patch of triangles around p.
  double potential_at(const Point2& p) const;
  double normal_stress_yy_at(const Point2& p) const;

 private:
  friend class FinitePairProblem;
  void newton();
  int locate(const Point2& p) const;
  const FinitePairProblem* problem_ = nullptr;
  std::vector<Point2> nodes_;
  std::vector<std::array<int, 3>> tris_;
  std::vector<Segment> segments_;
  std::vector<char> dirichlet_;
  std::vector<double> phi_;
  int newton_iterations_ = 0;
};

// What `claydem pb pair` reports: the forces on B on the finest mesh, refined by sqrt 2 in size
// until the estimate is below the tolerance. With more platelets the estimate covers every one
// but A (each over the largest |F| among them), and `on` holds the forces on all (A, B, C, ...).
struct PairSolution {
  PairForces on_b, on_a;
  std::vector<PairForces> on;
  double error_estimate = 0.0;   // relative, max of the two below
  double mesh_error = 0.0;       // |F_k - F_k-1| over |F|, with |F| of (Fx, Fy, torque / (L/2))
  double contour_error = 0.0;    // largest spread of the contours over |F|
  int levels = 0, nodes = 0, triangles = 0, newton_iterations = 0;
  bool converged = false;        // the estimate met the tolerance
  double midpoint_potential_v = 0.0;  // halfway between the centres (if in the fluid)
};
struct PairSolveOptions {
  double tolerance = 0.01;
  int max_levels = 7;
  PairMeshOptions mesh;
};
PairSolution solve_pair(const FinitePairProblem& problem, const PairSolveOptions& options = {});

}  // namespace claydem::pb
