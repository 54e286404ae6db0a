#pragma once
// report.md: of one variant (its fluid, law, stages, Cc, the double layer's cutoff and
// quadrature error, its figures), and of a sweep with its combined sweep.csv and e_logp.png.
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "case/model.hpp"
#include "case/progress.hpp"
#include "case/spec.hpp"
#include "dem/world.hpp"

namespace claydem::cases {

// Cc over 100-1000 kPa, DEM (target, measured sigma, e of the stages run) and theory (every
// stage); where the run has fewer than two stages there, also over its own loading branch.
struct CompressionIndices {
  double dem = NAN, theory = NAN;
  double lo_pa = 0.0, hi_pa = 0.0, own_dem = NAN, own_theory = NAN;
  bool own_range() const { return !std::isfinite(dem) && std::isfinite(own_dem); }
};
CompressionIndices compression_indices(const Progress& pr, const Model& m);

// One variant's report.md text; w may be null (no world built), pictures are the stages whose
// config_stage_NNN.png was drawn.
std::string report_text(const std::string& dir, const CaseSpec& spec, const Model& m,
                        const Progress& pr, const dem::World* w, bool complete,
                        const std::vector<int>& pictures);

// A sweep's sweep.csv, e_logp.png and report.md in out, of the variants whose runs are given
// (runs[k] empty: not run; names[k] is variant k's folder name).
void write_sweep_outputs(const std::string& out, const std::vector<CaseSpec>& variants,
                         const std::vector<Model>& models,
                         const std::vector<std::string>& names,
                         const std::vector<std::optional<Progress>>& runs);

}  // namespace claydem::cases
