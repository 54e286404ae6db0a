#include "case/model.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "dem/double_layer_pair.hpp"
#include "dem/generation.hpp"
#include "core/error.hpp"
#include "pb/semi_empirical.hpp"

namespace claydem::cases {

namespace {
// The surface's key the file gives (the first of those that set it), for an error in it.
std::string surface_at(const CaseSpec& s) {
  for (const char* k : {"clay.surface_potential_mv", "clay.surface_charge_c_per_m2",
                        "clay.cec_meq_per_g", "clay.specific_surface_m2_per_g"}) {
    if (s.places.count(k)) return s.at(k);
  }
  return s.file + ": [clay]";
}

double theory_half_gap(const pb::PressureLaw& law, double lo, double hi, double sigma) {
  return pb::half_gap_for_pressure(law, sigma, lo, hi);
}
}  // namespace

namespace {

// The fluid, the surface (a charge, from the CEC, or a potential) and its Stern layer.
void set_fluid_and_surface(const CaseSpec& s, Model& m) {
  m.fluid.eps_r = s.fluid.eps_r;
  m.fluid.temperature_k = s.fluid.temperature_k;
  try {
    m.fluid.ions = pb::parse_electrolyte(s.fluid.electrolyte, s.fluid.concentration_mol_per_l);
    pb::validate(m.fluid);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", s.at("fluid.electrolyte"), e.what()));
  }
  const ClaySpec& c = s.clay;
  if (c.surface_potential_mv != 0.0) {
    m.surface = pb::Surface::potential(c.surface_potential_mv * 1e-3);
  } else if (c.surface_charge_c_per_m2 != 0.0) {
    m.surface = pb::Surface::charge(c.surface_charge_c_per_m2);
  } else {
    m.surface = pb::Surface::from_cec(c.cec_meq_per_g, c.specific_surface_m2_per_g);
  }
  m.surface.stern.thickness_m = s.stern.thickness_m;
  m.surface.stern.relative_permittivity = s.stern.eps_r;
  m.surface.stern.site_density_per_m2 = s.stern.sites_per_m2;
  m.surface.stern.adsorption_energy_kt = s.stern.adsorption_kt;
  m.surface.stern.adsorbing_ion = s.stern.ion;
  try {
    pb::validate(m.surface);
    if (m.surface.stern.adsorbs()) pb::PlatePairSolver(m.fluid, m.surface);  // checks the ion
  } catch (const InputError& e) {
    throw InputError(fmt::format(
        "{}: {}", m.surface.stern.adsorbs() ? s.at("stern.ion") : surface_at(s), e.what()));
  }
}

// The key that chose a u-Kd law: the fit's formula, or the law's name.
std::string law_at(const CaseSpec& s) {
  return s.at(s.double_layer.law == Law::fit ? "double_layer.fit" : "double_layer.law");
}

// A u-Kd law, tabulated over the exact table's range: muParser state is not thread-safe, so the
// table is built with one law per thread.
std::shared_ptr<const pb::PressureLaw> tabulated_ukd_law(const CaseSpec& s, const Model& m) {
  const std::string spec =
      s.double_layer.law == Law::fit ? s.double_layer.fit : std::string(name(s.double_layer.law));
  try {
    pb::make_ukd_law(spec);
    if (!m.fluid.is_symmetric()) throw InputError("a u-Kd law needs a symmetric z:z electrolyte");
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", law_at(s), e.what()));
  }
  auto make = [&]() -> std::unique_ptr<pb::PressureLaw> {
    return std::make_unique<pb::SemiEmpiricalPressureLaw>(pb::make_ukd_law(spec), m.fluid,
                                                          m.surface);
  };
  try {
    return std::make_shared<pb::TabulatedPressureLaw>(pb::TabulatedPressureLaw::build(
        make, m.exact->min_half_gap_m(), m.exact->max_half_gap_m()));
  } catch (const SolverError& e) {
    // A law that evaluates, but not to a positive, finite pressure everywhere (u = sqrt(-1),
    // u = 1/(kd - kd)): the user's expression, so bad input naming it.
    throw InputError(fmt::format(
        "{}: '{}' does not give a positive, finite pressure at every half-gap of the table "
        "({:.3g} to {:.3g} nm): {}",
        law_at(s), spec, m.exact->min_half_gap_m() * 1e9, m.exact->max_half_gap_m() * 1e9,
        e.what()));
  }
}

// The exact table, and the DEM's law: the exact PB (tabulated or solved per gap), a u-Kd law,
// or none.
void set_laws(const CaseSpec& s, Model& m) {
  if (is_ukd(s.double_layer.law) && m.surface.stern.active()) {
    throw InputError(fmt::format(
        "{}: a u-Kd law knows no Stern layer or adsorption; use law = \"pb\" with one",
        s.at(m.surface.stern.present() ? "stern.thickness_nm" : "stern.sites_per_nm2")));
  }
  m.exact = std::make_shared<pb::TabulatedPressureLaw>(
      pb::TabulatedPressureLaw::exact(m.fluid, m.surface));
  switch (s.double_layer.law) {
    case Law::pb:
      m.law = m.exact;
      break;
    case Law::pb_direct:
      m.law = std::make_shared<pb::DirectPressureLaw>(m.fluid, m.surface);
      break;
    case Law::none:
      break;
    default:
      m.law = tabulated_ukd_law(s, m);
  }
}

// Van der Waals between the platelets, slabs of the clay's thickness (docs/pb.md, 5a): added to
// the DEM's law. Returns the exact total pressure the theory follows (null without it).
std::shared_ptr<const pb::PressureLaw> add_van_der_waals(const CaseSpec& s, Model& m) {
  const double hamaker = s.double_layer.hamaker_j;
  if (hamaker <= 0.0) return nullptr;
  if (!m.law) {
    throw InputError(fmt::format("{}: van der Waals needs a double-layer law (law = \"none\")",
                                 s.at("double_layer.hamaker_j")));
  }
  const pb::VanDerWaals vdw{hamaker, s.clay.thickness_m};
  m.law = std::make_shared<pb::WithVanDerWaals>(m.law, vdw);
  return std::make_shared<pb::WithVanDerWaals>(m.exact, vdw);
}

// The parallel-plate theory at stage k's stress. With van der Waals it follows the outer branch
// of the total pressure: loaded from a dispersed state, parallel plates sit at the largest
// half-gap where the total pressure is sigma; above the barrier they collapse to the floor
// (contact, e = 0).
TheoryPoint theory_point(const CaseSpec& s, const Model& m, const pb::PressureLaw* total_exact,
                         size_t k) {
  const double t = s.clay.thickness_m;
  const double lo = m.exact->min_half_gap_m(), hi = m.exact->max_half_gap_m();
  const double sigma = s.stages_pa[k];
  TheoryPoint p;
  p.sigma_v_pa = sigma;
  if (total_exact) {
    const double floor = s.double_layer.floor_half_gap_m;
    p.half_gap_m = pb::outermost_half_gap(*total_exact, sigma, floor, hi, false);
    if (p.half_gap_m == floor && total_exact->pressure_pa(floor) < sigma) p.half_gap_m = 0.0;
    p.void_ratio = p.void_ratio_law = 2.0 * p.half_gap_m / t;
    return p;
  }
  if (m.exact->pressure_pa(lo) < sigma || m.exact->pressure_pa(hi) > sigma) {
    throw InputError(
        fmt::format("{}: {:g} kPa is outside what the PB module covers for this fluid ({:.3g} to "
                    "{:.3g} kPa)",
                    s.stage_at(k), sigma / 1e3, m.exact->pressure_pa(hi) / 1e3,
                    m.exact->pressure_pa(lo) / 1e3));
  }
  p.half_gap_m = theory_half_gap(*m.exact, lo, hi, sigma);
  p.void_ratio = p.void_ratio_law = 2.0 * p.half_gap_m / t;
  if (m.law && m.law != m.exact && s.double_layer.law != Law::pb_direct) {
    try {
      p.void_ratio_law = 2.0 * theory_half_gap(*m.law, lo, hi, sigma) / t;
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: the law cannot carry the stage at {:g} kPa: {}",
                                   law_at(s), sigma / 1e3, e.what()));
    }
  }
  return p;
}

}  // namespace

Model build_model(const CaseSpec& s) {
  Model m;
  set_fluid_and_surface(s, m);
  set_laws(s, m);
  const auto total_exact = add_van_der_waals(s, m);
  m.law_description = m.law ? m.law->describe() : "none";
  for (size_t k = 0; k < s.stages_pa.size(); ++k) {
    m.theory.push_back(theory_point(s, m, total_exact.get(), k));
  }
  return m;
}

double cutoff_half_gap_m(const CaseSpec& s, const Model& m, double sigma) {
  return dem::cut_half_gap_m(m.law ? *m.law : *m.exact, s.double_layer.floor_half_gap_m,
                             s.double_layer.cutoff_pressure_fraction * sigma);
}

dem::StageControl stage_control(const CaseSpec& s) {
  dem::StageControl c = s.numerics.stage;
  c.criterion = s.numerics.solver == dem::Solver::fire ? dem::StageControl::Criterion::balance
                                                       : dem::StageControl::Criterion::kinetic;
  c.solid_density_kg_per_m3 = s.clay.solid_density_kg_per_m3;
  c.contact_stiffness_to_stress = s.contact.stiffness_to_stress;
  c.contact_tangential_to_normal = s.contact.tangential_to_normal;
  c.cutoff_pressure_fraction = s.double_layer.cutoff_pressure_fraction;
  return c;
}

namespace {

dem::LengthDistribution length_distribution(const ClaySpec& c) {
  using Kind = dem::LengthDistribution::Kind;
  dem::LengthDistribution lengths;
  switch (c.length_distribution) {
    case LengthShape::fixed:
      lengths.kind = Kind::fixed;
      break;
    case LengthShape::uniform:
      lengths.kind = Kind::uniform;
      break;
    case LengthShape::normal:
      lengths.kind = Kind::normal;
      break;
    case LengthShape::lognormal:
      lengths.kind = Kind::lognormal;
      break;
  }
  lengths.a = c.length_a_m;
  lengths.b = c.length_b_m;
  if (lengths.kind == Kind::normal || lengths.kind == Kind::lognormal) {
    lengths.min_m = c.length_min_m;
    lengths.max_m = c.length_max_m;
  }
  return lengths;
}

// The reach a pair can have at each stage: longest platelet, thickness, twice the cutoff, skin.
// At the start of stage k + 1 the cell still has stage k's size but the next cutoff: the
// geometry of stage k must hold the reach of both (need).
struct Reach {
  const CaseSpec& s;
  const Model& m;
  double max_length_m;
  double at(double sigma) const {
    const double t = s.clay.thickness_m;
    return max_length_m + t + 2.0 * (m.law ? cutoff_half_gap_m(s, m, sigma) : 0.0) + 0.3 * t;
  }
  double need(size_t k) const {
    const double r = at(s.stages_pa[k]);
    return k + 1 < s.stages_pa.size() ? std::max(r, at(s.stages_pa[k + 1])) : r;
  }
  double most() const {
    double r = 0.0;
    for (size_t k = 0; k < s.stages_pa.size(); ++k) r = std::max(r, need(k));
    return r;
  }
};

// A parallel stack: rows enough that the cell is more than twice the vertical reach (the
// platelets lie flat: thickness, twice the cutoff, skin) at every stage.
dem::Platelets stack_sample(const CaseSpec& s, const Model& m, const Reach& reach, double length_m,
                            dem::PeriodicCell& cell) {
  const double t = s.clay.thickness_m;
  int rows = 4;
  for (size_t k = 0; k < s.stages_pa.size(); ++k) {
    const double pitch = t + 2.0 * m.theory[k].half_gap_m;
    const double up = reach.need(k) - reach.max_length_m + 1.5 * t;
    rows = std::max(rows, static_cast<int>(std::ceil(2.2 * up / pitch)));
  }
  const int columns = s.sample.stack_columns;
  if (s.sample.platelets_given) rows = std::max(rows, (s.sample.platelets + columns - 1) / columns);
  dem::Platelets p =
      dem::parallel_stack(rows, columns, length_m, t, m.theory.front().half_gap_m, 1.1 * t, cell);
  if (cell.width_m < 2.05 * reach.most()) {
    throw InputError(fmt::format(
        "{}: a row of {} is {:.4g} nm wide, less than twice the reach of the double layer "
        "({:.4g} nm); use more columns or longer platelets",
        s.at("sample.stack_columns"), columns, cell.width_m * 1e9, reach.most() * 1e9));
  }
  return p;
}

dem::Platelets csv_sample(const CaseSpec& s, dem::PeriodicCell& cell) {
  cell = {s.sample.width_m, s.sample.height_m};
  dem::Platelets p = dem::read_configuration_csv(s.sample.file, cell, s.clay.thickness_m);
  if (p.size() < 2) {
    throw InputError(fmt::format("{}: {}: {} platelet(s); a sample needs at least 2 to carry a "
                                 "load between them",
                                 s.at("sample.file"), s.sample.file, p.size()));
  }
  return p;
}

// Random sequential placement of drawn lengths. The width is at least twice the largest reach;
// the height at the densest stage (theory void ratio, which a random assembly exceeds) at least
// twice the reach there.
dem::Platelets random_sample(const CaseSpec& s, const Model& m,
                             const dem::LengthDistribution& lengths, dem::PeriodicCell& cell) {
  const double t = s.clay.thickness_m;
  const int n = s.sample.platelets;
  std::vector<double> drawn(n);
  double solid = 0.0;
  std::mt19937_64 length_rng(s.sample.seed + 7919);
  for (auto& l : drawn) {
    l = lengths.sample(length_rng);
    solid += l * t;
  }
  const Reach reach{s, m, *std::max_element(drawn.begin(), drawn.end())};
  // The tightest stage for the height: theory void ratio against the reach it must hold.
  size_t tight = 0;
  double w_max = HUGE_VAL;
  for (size_t k = 0; k < s.stages_pa.size(); ++k) {
    const double w = (1.0 + m.theory[k].void_ratio) * solid / (2.2 * reach.need(k));
    if (w < w_max) {
      w_max = w;
      tight = k;
    }
  }
  const double e_min = m.theory[tight].void_ratio;
  const double e0 = s.sample.initial_void_ratio > 0.0
                        ? s.sample.initial_void_ratio
                        : std::max(10.0, 1.5 * m.theory.front().void_ratio);
  const double w_min = 2.2 * reach.most();
  if (w_min > w_max) {
    const int needed = static_cast<int>(std::ceil(n * w_min / w_max));
    throw InputError(fmt::format(
        "{}: {} platelets are too few for this loading: the cell must be "
        "at least {:.4g} nm wide for the double layer's reach, but then it would be only "
        "{:.4g} nm tall at {:g} kPa (e = {:.3g}), less than twice the reach there. Use at "
        "least {} platelets, shorter platelets, lower stresses or a larger "
        "double_layer.cutoff_pressure_fraction",
        s.at("sample.platelets"), n, w_min * 1e9, (1.0 + e_min) * solid / w_min * 1e9,
        s.stages_pa[tight] / 1e3, e_min, needed));
  }
  double e_low = HUGE_VAL;
  for (const auto& q : m.theory) e_low = std::min(e_low, q.void_ratio);
  const double width = std::clamp(std::sqrt((1.0 + e_low) * solid), w_min, w_max);
  cell = {width, (1.0 + e0) * solid / width};
  dem::Orientation o;
  o.isotropic = s.sample.orientation == Orientation::isotropic;
  o.mean_angle_rad = s.sample.mean_angle_rad;
  o.spread_rad = s.sample.spread_rad;
  const double clearance =
      s.sample.clearance_m > 0.0 ? s.sample.clearance_m : 0.5 * m.theory.front().half_gap_m;
  std::mt19937_64 rng(s.sample.seed);
  try {
    return dem::random_sequential(drawn, cell, t, o, rng, clearance / t);
  } catch (const InputError& e) {
    throw InputError(fmt::format(
        "{}: sample: {} (the placement used e = {:.3g} and a clearance of {:.3g} nm: raise "
        "sample.initial_void_ratio or lower sample.clearance_nm)",
        s.file, e.what(), e0, clearance * 1e9));
  }
}

// kn fixed, or kn = stiffness_to_stress x the first stage's stress (each stage resets it).
dem::ContactLaw contact_law(const CaseSpec& s) {
  dem::ContactLaw contact;
  contact.normal_stiffness_pa = s.contact.stiffness_to_stress > 0.0
                                    ? s.contact.stiffness_to_stress * s.stages_pa.front()
                                    : s.contact.normal_stiffness_pa;
  contact.tangential_stiffness_pa = s.contact.tangential_to_normal * contact.normal_stiffness_pa;
  contact.friction = s.contact.friction;
  contact.damping_ratio = s.contact.damping_ratio;
  return contact;
}

dem::Numerics numerics(const CaseSpec& s, int threads) {
  dem::Numerics num;
  num.time_step_factor = s.numerics.time_step_factor;
  num.mass_scale = s.numerics.mass_scale;
  num.damping = s.numerics.damping;
  num.damping_coefficient = s.numerics.damping_coefficient;
  num.double_layer_max_interval = s.numerics.double_layer_max_interval;
  num.double_layer_hold_force_fraction = s.numerics.double_layer_hold_force_fraction;
  num.solver = s.numerics.solver;
  num.fire.masses = s.numerics.fire_masses;
  num.threads = threads;
  return num;
}

}  // namespace

std::unique_ptr<dem::World> build_world(const CaseSpec& s, const Model& m, int threads,
                                        bool end_terms) {
  const dem::LengthDistribution lengths = length_distribution(s.clay);
  dem::PeriodicCell cell;
  dem::Platelets p;
  switch (s.sample.generation) {
    case Generation::stack:
      p = stack_sample(s, m, Reach{s, m, lengths.max_length_m()}, lengths.a, cell);
      break;
    case Generation::csv:
      p = csv_sample(s, cell);
      break;
    case Generation::random:
      p = random_sample(s, m, lengths, cell);
      break;
  }
  // The cell is checked against the reach here too (a csv sample's cell is the file's own;
  // the other samples are made wide and tall enough above).
  try {
    auto w = std::make_unique<dem::World>(std::move(p), cell, s.clay.thickness_m,
                                          s.clay.solid_density_kg_per_m3, contact_law(s),
                                          numerics(s, threads));
    if (m.law) {
      dem::DoubleLayer ddl;
      ddl.law = m.law;
      ddl.floor_half_gap_m = s.double_layer.floor_half_gap_m;
      ddl.panels = s.double_layer.panels;
      ddl.quadrature = s.double_layer.quadrature;
      ddl.cutoff_half_gap_m = cutoff_half_gap_m(s, m, s.stages_pa.front());
      ddl.pair = s.double_layer.pair;
      ddl.kernel_piece_points = s.double_layer.kernel_piece_points;
      if (ddl.pair == dem::DoubleLayer::Pair::kernel && end_terms) {
        // The end terms for this fluid and surface, from 2D PB solves (seconds).
        const dem::KernelEnds ends =
            dem::calibrate_kernel_ends(m.fluid, m.surface, s.clay.thickness_m, threads);
        ddl.end_separation_m = ends.separation_m;
        ddl.end_length_m = ends.calibration_length_m;
        ddl.end_ratio_m = ends.ratio_m;
      }
      w->set_double_layer(ddl);
    }
    return w;
  } catch (const InputError& e) {
    throw InputError(fmt::format(
        "{}: {}", s.at(s.sample.generation == Generation::csv ? "sample.width_nm" : "sample"),
        e.what()));
  }
}

double compression_index(const std::vector<double>& target, const std::vector<double>& sigma,
                         const std::vector<double>& e, double lo, double hi) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  double peak = 0.0;
  for (size_t k = 0; k < sigma.size(); ++k) {
    if (target[k] < peak) break;  // the loading branch only
    peak = target[k];
    if (target[k] < lo * (1 - 1e-9) || target[k] > hi * (1 + 1e-9)) continue;
    const double x = std::log10(sigma[k]);
    sx += x;
    sy += e[k];
    sxx += x * x;
    sxy += x * e[k];
    ++n;
  }
  if (n < 2) return NAN;
  return -(n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace claydem::cases
