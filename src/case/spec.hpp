#pragma once
// A case, as read from case.toml (docs/cases.md lists every key with its unit, default and
// range). One CaseSpec is one variant: a case with sweeps expands into several.
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dem/double_layer.hpp"
#include "dem/oedometer.hpp"
#include "dem/world.hpp"

namespace claydem::cases {

// ---- the choices a case key offers, as enums ------------------------------------------------
// Choices<E>::list names each value of E; the schema's allowed values for the key (reader.cpp,
// docs/cases.md) are these names, in this order, and the reader turns the text into E.
template <class E>
struct Choice {
  E value;
  const char* name;
};
template <class E>
struct Choices;

enum class LengthShape { fixed, uniform, normal, lognormal };
template <>
struct Choices<LengthShape> {
  static constexpr Choice<LengthShape> list[] = {{LengthShape::fixed, "fixed"},
                                                 {LengthShape::uniform, "uniform"},
                                                 {LengthShape::normal, "normal"},
                                                 {LengthShape::lognormal, "lognormal"}};
};
// When the given thickness and 2 / (rho_s S) differ: an error, or which one wins.
enum class Consistency { check, thickness, specific_surface };
template <>
struct Choices<Consistency> {
  static constexpr Choice<Consistency> list[] = {{Consistency::check, "check"},
                                                 {Consistency::thickness, "thickness"},
                                                 {Consistency::specific_surface,
                                                  "specific_surface"}};
};
enum class Law { pb, pb_direct, weak_overlap, strong_overlap, fit, none };
template <>
struct Choices<Law> {
  static constexpr Choice<Law> list[] = {{Law::pb, "pb"},
                                         {Law::pb_direct, "pb-direct"},
                                         {Law::weak_overlap, "weak-overlap"},
                                         {Law::strong_overlap, "strong-overlap"},
                                         {Law::fit, "fit"},
                                         {Law::none, "none"}};
};
// A u-Kd law (a semi-empirical fit, not the exact PB).
inline bool is_ukd(Law l) { return l != Law::pb && l != Law::pb_direct && l != Law::none; }
template <>
struct Choices<dem::DoubleLayer::Quadrature> {
  static constexpr Choice<dem::DoubleLayer::Quadrature> list[] = {
      {dem::DoubleLayer::Quadrature::pieces, "pieces"},
      {dem::DoubleLayer::Quadrature::panels, "panels"}};
};
template <>
struct Choices<dem::DoubleLayer::Pair> {
  static constexpr Choice<dem::DoubleLayer::Pair> list[] = {
      {dem::DoubleLayer::Pair::local_gap, "local-gap"},
      {dem::DoubleLayer::Pair::kernel, "kernel"}};
};
enum class Generation { random, stack, csv };
template <>
struct Choices<Generation> {
  static constexpr Choice<Generation> list[] = {
      {Generation::random, "random"}, {Generation::stack, "stack"}, {Generation::csv, "csv"}};
};
enum class Orientation { isotropic, aligned };
template <>
struct Choices<Orientation> {
  static constexpr Choice<Orientation> list[] = {{Orientation::isotropic, "isotropic"},
                                                 {Orientation::aligned, "aligned"}};
};
template <>
struct Choices<dem::Solver> {
  static constexpr Choice<dem::Solver> list[] = {{dem::Solver::fire, "fire"},
                                                 {dem::Solver::dynamics, "dynamics"}};
};
template <>
struct Choices<dem::FireMasses> {
  static constexpr Choice<dem::FireMasses> list[] = {{dem::FireMasses::stiffness, "stiffness"},
                                                     {dem::FireMasses::true_ratios, "true"}};
};
template <>
struct Choices<dem::Damping> {
  static constexpr Choice<dem::Damping> list[] = {{dem::Damping::local, "local"},
                                                  {dem::Damping::viscous, "viscous"},
                                                  {dem::Damping::none, "none"}};
};
enum class Snapshots { all, none };
template <>
struct Choices<Snapshots> {
  static constexpr Choice<Snapshots> list[] = {{Snapshots::all, "all"}, {Snapshots::none, "none"}};
};
enum class Pictures { ends, all, none };
template <>
struct Choices<Pictures> {
  static constexpr Choice<Pictures> list[] = {
      {Pictures::ends, "ends"}, {Pictures::all, "all"}, {Pictures::none, "none"}};
};

// The name of a choice, as the case file writes it.
template <class E>
std::string_view name(E v) {
  for (const auto& c : Choices<E>::list) {
    if (c.value == v) return c.name;
  }
  return "?";
}
// Its names joined by '|' (the schema's allowed values).
template <class E>
std::string choice_names() {
  std::string out;
  for (const auto& c : Choices<E>::list) {
    if (!out.empty()) out += '|';
    out += c.name;
  }
  return out;
}

// The settings of a case, each as the reader resolved it: the defaults live in the schema
// (reader.cpp) alone, so these members are set by the reader, never by their initialisers.
struct ClaySpec {
  double specific_surface_m2_per_g = 0.0;
  double cec_meq_per_g = 0.0;
  double surface_charge_c_per_m2 = 0.0;  // 0: from CEC and specific surface
  double surface_potential_mv = 0.0;     // nonzero: constant potential instead of charge
  double solid_density_kg_per_m3 = 0.0;
  double thickness_m = 0.0;  // resolved: given, or 2 / (rho_s S)
  LengthShape length_distribution = LengthShape::uniform;
  double length_a_m = 0.0, length_b_m = 0.0;      // see dem::LengthDistribution
  double length_min_m = 0.0, length_max_m = 0.0;  // truncation (normal, lognormal)
};

struct FluidSpec {
  std::string electrolyte;  // a salt name, a mixture or an ion list
  double concentration_mol_per_l = 0.0;
  double eps_r = 0.0;
  double temperature_k = 0.0;
};

struct DoubleLayerSpec {
  Law law = Law::pb;
  std::string fit;  // the u-Kd formula for law = fit
  int panels = 0;
  dem::DoubleLayer::Quadrature quadrature = dem::DoubleLayer::Quadrature::pieces;
  dem::DoubleLayer::Pair pair = dem::DoubleLayer::Pair::local_gap;
  int kernel_piece_points = 8;  // pair = kernel with quadrature = pieces
  double cutoff_pressure_fraction = 0.0;
  double floor_half_gap_m = 0.0;
  double hamaker_j = 0.0;  // van der Waals between the platelets; 0: none
};

// A Stern layer on every surface (docs/pb.md, section 5a); thickness 0: none.
struct SternSpec {
  double thickness_m = 0.0;
  double eps_r = 0.0;
  double sites_per_m2 = 0.0;  // specific adsorption; 0: none
  double adsorption_kt = 0.0;
  std::string ion;  // "": the counter-ion of largest |z|
};

struct ContactSpec {
  double normal_stiffness_pa = 0.0;
  double stiffness_to_stress = 0.0;  // > 0: kn = this x sigma_v per stage; 0: fixed
  double tangential_to_normal = 0.0;
  double friction = 0.0;
  double damping_ratio = 0.0;
};

struct SampleSpec {
  Generation generation = Generation::random;
  int platelets = 0;
  bool platelets_given = false;  // stack: else just enough rows
  unsigned seed = 0;
  double initial_void_ratio = 0.0;  // random; 0: 1.5 x theory at the first stage
  double clearance_m = 0.0;         // random; 0: the theory half-gap at the first stage
  Orientation orientation = Orientation::isotropic;
  double mean_angle_rad = 0.0, spread_rad = 0.0;
  std::string file;                      // csv: x_m, y_m, angle_rad, length_m
  double width_m = 0.0, height_m = 0.0;  // csv: the cell
  int stack_columns = 0;                 // stack: platelets per row
};

struct NumericsSpec {
  int threads = 0;  // 0: all cores (or --threads)
  dem::Solver solver = dem::Solver::fire;  // docs/numerics.md, "Relaxation solver"
  dem::FireMasses fire_masses = dem::FireMasses::stiffness;
  double time_step_factor = 0.0;
  double mass_scale = 0.0;
  dem::Damping damping = dem::Damping::local;
  double damping_coefficient = 0.0;
  int double_layer_max_interval = 0;  // multiple time steps: hold the double layer this long
  double double_layer_hold_force_fraction = 0.0;  // fire: the motion rule's share of the tolerance
  // The stage's servo, convergence test and step budget: the numerics.* keys of the same
  // names (max_steps and min_steps: max_steps_per_stage, min_steps_per_stage). The settings
  // that come from other sections (the criterion, the solid density, the contact stiffness,
  // the cutoff) are added by stage_control (model.hpp).
  dem::StageControl stage;
  double checkpoint_every_s = 0.0;
};

struct OutputSpec {
  Snapshots snapshots = Snapshots::all;
  Pictures pictures = Pictures::ends;
  std::vector<int> picture_stages;  // from 1; overrides `pictures` when given
  bool plots = true;
  std::string experimental_csv;  // sigma_v_kPa, void_ratio (resolved to a path)
};

// "file:line:column: key" where `places` (key -> "file:line:column") holds key, else
// "file: key": how an error names the key it is about.
inline std::string key_place(const std::map<std::string, std::string>& places,
                             const std::string& file, const std::string& key) {
  const auto it = places.find(key);
  return (it != places.end() ? it->second : file) + ": " + key;
}

struct CaseSpec {
  std::string directory, file;  // the case folder and its case.toml
  std::string title;
  std::string variant;  // "" for a single run; else "key=value,..." of the swept keys
  std::vector<std::pair<std::string, std::string>> swept;  // key path, value text
  ClaySpec clay;
  FluidSpec fluid;
  DoubleLayerSpec double_layer;
  SternSpec stern;
  ContactSpec contact;
  SampleSpec sample;
  std::vector<double> stages_pa;
  NumericsSpec numerics;
  OutputSpec output;
  std::string source_text;  // case.toml as read
  // Where the file gives each key it gives ("file:line:column" of the value, the chosen one of
  // a sweep), and each stage ("file:line:column: key" of the list element, or of the series'
  // first_kpa or last_kpa): errors found after reading name the line too.
  std::map<std::string, std::string> places;
  std::vector<std::string> stage_places;
  // "file:line:column: key" where the file gives key, else "file: key".
  std::string at(const std::string& key) const { return key_place(places, file, key); }
  // The same for stage k (0-based), else "file: loading".
  std::string stage_at(size_t k) const {
    return k < stage_places.size() ? stage_places[k] : file + ": loading";
  }
};

// Reads DIR/case.toml: every variant, validated (InputError naming file:line:column, the key
// and what is allowed). Nothing is written.
std::vector<CaseSpec> load_case(const std::string& directory);
// The same from case.toml's text, named `file` in errors; relative paths resolve in directory.
std::vector<CaseSpec> parse_case(const std::string& text, const std::string& file,
                                 const std::string& directory);

// The key reference of docs/cases.md, as a Markdown table.
std::string key_reference_markdown();

}  // namespace claydem::cases
