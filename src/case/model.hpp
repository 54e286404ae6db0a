#pragma once
// From a case to the objects that run it: the fluid and surface, the pressure laws, the
// sample, the stage control, and the parallel-plate theory (docs/cases.md, "What a case runs").
#include <memory>
#include <string>
#include <vector>

#include "case/spec.hpp"
#include "dem/oedometer.hpp"
#include "pb/pressure_law.hpp"

namespace claydem::cases {

struct TheoryPoint {
  double sigma_v_pa = 0.0;
  double half_gap_m = 0.0;
  double void_ratio = 0.0;      // 2 d / t (exact PB, Gouy-Chapman)
  double void_ratio_law = 0.0;  // the same with the case's own law (equal for pb, pb-direct)
};

struct Model {
  pb::Fluid fluid;
  pb::Surface surface;
  std::shared_ptr<const pb::TabulatedPressureLaw> exact;  // exact PB, for the theory
  std::shared_ptr<const pb::PressureLaw> law;             // what the DEM uses; null: none
  std::string law_description;
  std::vector<TheoryPoint> theory;  // at every stage
};

// Builds the fluid, surface and laws and the theory at the stages. InputError names the key.
Model build_model(const CaseSpec& spec);

// The cell and sample: checked to hold the double layer's reach at every stage (else
// InputError with the number of platelets that would).
// With double_layer.pair = "kernel" it calibrates the end terms (2D PB solves, seconds) unless
// end_terms is false: a world built only to check the sample and cell needs none.
std::unique_ptr<dem::World> build_world(const CaseSpec& spec, const Model& model, int threads,
                                        bool end_terms = true);

dem::StageControl stage_control(const CaseSpec& spec);

// Where the law's pressure falls to cutoff_pressure_fraction x sigma.
double cutoff_half_gap_m(const CaseSpec& spec, const Model& model, double sigma_pa);

// Compression index -de/dlog10(sigma) by least squares over the loading stages whose target
// lies in [lo, hi] Pa (the measured sigma enters the fit); NaN with fewer than two.
double compression_index(const std::vector<double>& target_pa, const std::vector<double>& sigma_pa,
                         const std::vector<double>& e, double lo_pa = 1e5, double hi_pa = 1e6);

}  // namespace claydem::cases
