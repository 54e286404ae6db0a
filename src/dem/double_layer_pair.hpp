#pragma once
// The DEM's double-layer model for one isolated pair, in the geometry of `claydem pb pair`
// (pb/finite_pair.hpp): what the assembly would put on platelet B, to set beside the 2D
// Poisson-Boltzmann solve. The model is the one a case builds: the tabulated exact PB law, the
// exact (pieces) quadrature, the floor of 0.05 nm, the cutoff where the pressure has fallen
// below 1e-9 of its value at the pair's closest approach.
//
// And the pair-kernel model (DoubleLayer::Pair::kernel) for the same pair, with its end terms
// calibrated on 2D PB solves of stacked pairs (docs/validation.md, "A pair kernel with end
// terms").
#include <memory>
#include <vector>

#include "pb/electrolyte.hpp"
#include "pb/finite_pair.hpp"
#include "pb/surface.hpp"

namespace claydem::dem {

class EndKernels;
class GapEnergy;
class PairKernel;

struct DoubleLayerPairForces {
  double fx_n_per_m = 0.0, fy_n_per_m = 0.0, torque_n = 0.0;  // on B, torque about its centre
};

DoubleLayerPairForces double_layer_pair(const pb::Fluid& fluid, const pb::Surface& surface,
                                        const pb::PairGeometry& geometry);

// The end terms: at each calibration length, an end kernel, the Abel inversion of
// rho(D) = r(D) Pi(D / 2), with r interpolated linearly in ln D between the nodes (m) and held
// beyond them (EndKernels: a pair between two lengths takes both, weighted in 1 / L). D is the
// distance from the middle of an end face to the other face: the nodes are at t / 2 + 2 h of
// the stacked pairs' half-gaps h.
struct KernelEnds {
  std::vector<double> separation_m, half_gap_m;
  std::vector<double> calibration_length_m;  // of the stacked pairs that set them, ascending
  std::vector<std::vector<double>> ratio_m;  // r at the nodes, one row per length
  std::vector<std::vector<double>> stacked_2d_n_per_m;  // their 2D PB normal forces
};
std::shared_ptr<const EndKernels> end_kernel(const KernelEnds& ends, const GapEnergy& gap);

// Nodes at half-gaps of 0.05, 0.1, 0.3, 1 and 3 Debye lengths (none below 0.06 nm), set so
// that the kernel model's normal force on stacked pairs 2 and 5 Debye lengths long (at least
// 4 t; one length where these are within 25 % of each other) is the 2D PB's at each (2D solves
// to 1 %, on up to `threads` cores).
KernelEnds calibrate_kernel_ends(const pb::Fluid& fluid, const pb::Surface& surface,
                                 double thickness_m, int threads = 1);

// Both models for the pair and any further platelets beside it (placed as for the 2D solve,
// pb::FinitePairProblem): the forces on every platelet, A, B, C, ... (the local gap, then the
// kernel with these end terms, none where ends is empty).
std::vector<DoubleLayerPairForces> double_layer_assembly(const pb::Fluid& fluid,
                                                         const pb::Surface& surface,
                                                         const pb::PairGeometry& geometry,
                                                         const std::vector<pb::Placement>& more);
std::vector<DoubleLayerPairForces> kernel_assembly(const pb::Fluid& fluid,
                                                   const pb::Surface& surface,
                                                   const pb::PairGeometry& geometry,
                                                   const std::vector<pb::Placement>& more,
                                                   const KernelEnds& ends);

}  // namespace claydem::dem
