// case.toml: the schema (one table of every key), strict reading, sweeps (docs/cases.md).
#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "case/spec.hpp"
#include "io/atomic_file.hpp"
#include "io/csv.hpp"
#include "core/error.hpp"

namespace claydem::cases {
namespace {

enum class Kind { number, integer, text, boolean, numbers };

struct Key {
  const char* path;
  Kind kind;
  const char* default_text;
  double lo, hi;  // allowed range (numbers), inclusive unless open
  bool lo_open, hi_open;
  std::string choices;  // text keys: allowed values separated by '|' (choice_names), or "" for
                       // free text
  // default_text is the default itself where it is a literal (a number, a choice, true or
  // false): the reader takes it from here (Reader::value, choice, flag), so it is written once.
  const char* doc;
};

constexpr double kInf = HUGE_VAL;

// Every key a case file may hold. The reader, the checks and docs/cases.md all use this table.
const std::vector<Key>& schema() {
  static const std::vector<Key> keys = {
      {"title", Kind::text, "the folder name", 0, 0, false, false, "", "a title for reports"},
      // clay
      {"clay.specific_surface_m2_per_g", Kind::number, "800", 0, 3000, true, false, "",
       "total specific surface S (m^2/g)"},
      {"clay.cec_meq_per_g", Kind::number, "1.0", 0, 5, true, false, "",
       "cation exchange capacity; sigma = -CEC F / S"},
      {"clay.surface_charge_c_per_m2", Kind::number, "from CEC", -0.5, 0, false, true, "",
       "surface charge density (negative); replaces the CEC"},
      {"clay.surface_potential_mv", Kind::number, "none", -1000, 1000, false, false, "",
       "constant surface potential instead of constant charge (mV)"},
      {"clay.solid_density_kg_per_m3", Kind::number, "2750", 1000, 6000, false, false, "",
       "solid density rho_s"},
      {"clay.thickness_nm", Kind::number, "2 / (rho_s S)", 0.1, 20, false, false, "",
       "platelet thickness t"},
      {"clay.consistency", Kind::text, "check", 0, 0, false, false,
       choice_names<Consistency>(),
       "when t and 2/(rho_s S) differ by more than 5 %: error (check), or which one wins"},
      {"clay.length_distribution", Kind::text, "uniform", 0, 0, false, false,
       choice_names<LengthShape>(), "platelet length distribution"},
      {"clay.length_nm", Kind::number, "-", 1, 1e5, false, false, "", "fixed: the length"},
      {"clay.length_min_nm", Kind::number, "20 t (uniform)", 1, 1e5, false, false, "",
       "uniform: lower bound; normal, lognormal: truncation"},
      {"clay.length_max_nm", Kind::number, "50 t (uniform)", 1, 1e5, false, false, "",
       "uniform: upper bound; normal, lognormal: truncation"},
      {"clay.length_mean_nm", Kind::number, "-", 1, 1e5, false, false, "", "normal: mean"},
      {"clay.length_sd_nm", Kind::number, "-", 0, 1e5, true, false, "",
       "normal: standard deviation"},
      {"clay.length_median_nm", Kind::number, "-", 1, 1e5, false, false, "", "lognormal: median"},
      {"clay.length_log_sd", Kind::number, "-", 0, 3, true, false, "",
       "lognormal: standard deviation of ln L"},
      // fluid
      {"fluid.electrolyte", Kind::text, "NaCl", 0, 0, false, false, "",
       "a salt (NaCl KCl LiCl CaCl2 MgCl2 Na2SO4), a mixture 'NaCl:1e-3+CaCl2:1e-4' (mol/L) "
       "or ions 'Na+:1e-3,Cl-:1e-3'"},
      {"fluid.concentration_mol_per_l", Kind::number, "1e-3", 0, 5, true, false, "",
       "concentration of a single named salt"},
      // The ranges the PB module supports (pb::validate), so a value outside is named here.
      {"fluid.eps_r", Kind::number, "78.54", 2, 100, false, false, "",
       "relative permittivity of the pore fluid"},
      {"fluid.temperature_k", Kind::number, "298.15", 273, 373, false, false, "", "temperature"},
      // double layer
      {"double_layer.law", Kind::text, "pb", 0, 0, false, false,
       choice_names<Law>(),
       "pressure law: exact PB (tabulated), a CVODE solve per gap, a u-Kd law, or none"},
      {"double_layer.fit", Kind::text, "-", 0, 0, false, false, "",
       "law = fit: 'u = EXPR' or 'log10u = EXPR' pieces, 'for kd in [a, b]' (docs/pb.md)"},
      {"double_layer.panels", Kind::integer, "4", 1, 64, false, false, "",
       "with `quadrature = \"panels\"`: panels per face, 4 Gauss points each; every stage "
       "reports the error this leaves (docs/numerics.md, \"Quadrature error\")"},
      {"double_layer.quadrature", Kind::text, "pieces", 0, 0, false, false, choice_names<dem::DoubleLayer::Quadrature>(),
       "pieces: the facing region cut where the integrand is not smooth and each smooth piece "
       "integrated exactly from V and its antiderivative (errors below 6e-8 of the stress); "
       "panels: `panels` fixed Gauss panels per face, about 3.5x faster at 2 panels but with "
       "errors of 1 % to a third of the stress in random assemblies at 4 panels "
       "(docs/numerics.md, \"Quadrature error\")"},
      {"double_layer.pair", Kind::text, "local-gap", 0, 0, false, false,
       choice_names<dem::DoubleLayer::Pair>(),
       "the pair model: local-gap, the parallel-plate energy at each local gap; kernel, the "
       "pair kernel with end terms calibrated on 2D PB solves of stacked pairs (law = \"pb\"; "
       "docs/dem.md, \"Pair kernel\")"},
      {"double_layer.kernel_piece_points", Kind::integer, "8", 2, 64, false, false, "",
       "with pair = \"kernel\" and quadrature = \"pieces\": Gauss points per piece of the "
       "kernel's graded rule (docs/dem.md, \"Pair kernel\")"},
      {"double_layer.cutoff_pressure_fraction", Kind::number, "1e-3", 0, 0.1, true, false, "",
       "drop gaps whose pressure is below this fraction of the stage stress"},
      {"double_layer.floor_half_gap_nm", Kind::number,
       "0.05, or 0.15 with hamaker_j (+ stern.thickness_nm)", 0.01, 6, false, false, "",
       "below this half-gap the pressure is held (with van der Waals: half the minimum "
       "separation)"},
      {"double_layer.hamaker_j", Kind::number, "0 (none)", 0, 1e-18, false, false, "",
       "Hamaker constant A_H: van der Waals attraction between the platelets as slabs of "
       "clay.thickness_nm (docs/pb.md, section 5a)"},
      // Stern layer (docs/pb.md, section 5a)
      {"stern.thickness_nm", Kind::number, "0 (none)", 0, 5, false, false, "",
       "Stern layer: a charge-free layer on each surface; the diffuse layer starts this far out"},
      {"stern.eps_r", Kind::number, "-", 1, 100, false, false, "",
       "relative permittivity eps_S of the Stern layer (needed with a thickness)"},
      {"stern.sites_per_nm2", Kind::number, "0 (no adsorption)", 0, 20, false, false, "",
       "specific adsorption: counter-ion sites per nm^2 at the surface (a Stern-Langmuir "
       "isotherm; with or without a layer)"},
      {"stern.adsorption_kt", Kind::number, "-", -100, 100, false, false, "",
       "adsorption energy Phi in kT (> 0 binds; needed with sites)"},
      {"stern.ion", Kind::text, "the counter-ion of largest valence", 0, 0, false, false, "",
       "the adsorbing counter-ion, named as in the fluid (Na+, Ca2+, ...)"},
      // contact
      {"contact.normal_stiffness_pa", Kind::number, "1e9", 0, 1e14, true, false, "",
       "normal spring kn ((N/m)/m), used when stiffness_to_stress = 0"},
      {"contact.stiffness_to_stress", Kind::number, "1000", 0, 1e7, false, false, "",
       "kn = this x sigma_v at each stage (overlaps ~ (L/t)/this of t); 0 when normal_stiffness_pa "
       "is given"},
      {"contact.tangential_to_normal", Kind::number, "0.5", 0, 1, true, false, "", "kt / kn"},
      {"contact.friction", Kind::number, "0.3", 0, 2, false, false, "", "Coulomb coefficient"},
      {"contact.damping_ratio", Kind::number, "0.1", 0, 1, false, true, "",
       "normal dashpot, fraction of critical"},
      // sample
      {"sample.generation", Kind::text, "random", 0, 0, false, false, choice_names<Generation>(),
       "random placement, an ordered parallel stack, or a CSV file"},
      {"sample.platelets", Kind::integer, "1000", 2, 1e6, false, false, "",
       "number of platelets (stack: rounded up to full rows)"},
      {"sample.seed", Kind::integer, "1", 0, 4294967295.0, false, false, "", "random seed"},
      {"sample.seeds", Kind::integer, "-", 2, 1000, false, false, "",
       "an ensemble: N seeds from sample.seed on (seed, seed + 1, ...), or a list of seeds; "
       "the report gives their statistics (docs/user-guide.md, \"Ensembles\")"},
      {"sample.initial_void_ratio", Kind::number, "max(10, 1.5 x theory at stage 1)", 0.1, 1e4,
       false, false, "", "random: void ratio of the placed sample"},
      {"sample.clearance_nm", Kind::number, "d(stage 1) / 2", 0, 1e4, false, false, "",
       "random: least surface gap between placed platelets (default half the theory half-gap)"},
      {"sample.orientation", Kind::text, "isotropic", 0, 0, false, false, choice_names<Orientation>(),
       "random: orientation of placed platelets"},
      {"sample.mean_angle_deg", Kind::number, "0", -90, 90, false, false, "",
       "aligned: mean angle from the horizontal"},
      {"sample.spread_deg", Kind::number, "0", 0, 90, false, false, "",
       "aligned: standard deviation of the angle"},
      {"sample.file", Kind::text, "-", 0, 0, false, false, "",
       "csv: x_m, y_m, angle_rad, length_m, relative to the case folder (metres; every centre "
       "inside the cell, no two platelets overlapping by more than half the thickness)"},
      {"sample.width_nm", Kind::number, "-", 1, 1e7, false, false, "", "csv: cell width"},
      {"sample.height_nm", Kind::number, "-", 1, 1e7, false, false, "", "csv: cell height"},
      {"sample.stack_columns", Kind::integer, "3", 1, 1000, false, false, "",
       "stack: platelets per row"},
      // loading
      {"loading.stages_kpa", Kind::numbers, "-", 0, 1e6, true, false, "",
       "vertical stress of each stage, in order (decreasing values unload)"},
      {"loading.first_kpa", Kind::number, "-", 0, 1e6, true, false, "",
       "instead of stages_kpa: a geometric series from first_kpa"},
      {"loading.last_kpa", Kind::number, "-", 0, 1e6, true, false, "", "... to last_kpa"},
      {"loading.factor", Kind::number, "2", 1, 100, true, false, "", "... by this factor"},
      {"loading.unload_kpa", Kind::numbers, "[]", 0, 1e6, true, false, "",
       "stages appended after the loading, for rebound, each below the one before"},
      // numerics
      {"numerics.threads", Kind::integer, "all cores", 0, 1024, false, false, "",
       "OpenMP threads (--threads overrides)"},
      {"numerics.solver", Kind::text, "fire", 0, 0, false, false, choice_names<dem::Solver>(),
       "fire: FIRE 2.0 relaxation to each stage's equilibrium on per-platelet masses; "
       "dynamics: damped velocity Verlet at the true (scaled) masses, a physical path"},
      {"numerics.fire_masses", Kind::text, "stiffness", 0, 0, false, false,
       choice_names<dem::FireMasses>(),
       "fire: stiffness: each platelet's mass scaled to its own stiffness; true: the true "
       "masses times one factor, so that platelets accelerate as under dynamics"},
      {"numerics.time_step_factor", Kind::number, "0.5", 0, 1, true, false, "",
       "dt over the stability limit of the stiffest mode"},
      {"numerics.mass_scale", Kind::number, "1", 0, 1e12, true, false, "",
       "multiplies every mass and inertia"},
      {"numerics.damping", Kind::text, "local", 0, 0, false, false, choice_names<dem::Damping>(),
       "Cundall local damping, viscous, or none"},
      {"numerics.damping_coefficient", Kind::number, "0.7", 0, 1e12, false, false, "",
       "local: alpha in [0, 1); viscous: 1/s"},
      {"numerics.double_layer_max_interval", Kind::integer, "1", 1, 1000, false, false, "",
       "multiple time steps: hold each platelet's double layer for up to this many steps, "
       "within its stability limit (dynamics) or its force tolerance (fire: "
       "double_layer_hold_force_fraction) (1: every step; see docs/numerics.md before raising "
       "it)"},
      {"numerics.double_layer_hold_force_fraction", Kind::number, "0.3", 0, 1, false, false, "",
       "fire, with holds: a platelet's double layer is held while its estimated force error "
       "stays within this fraction of the stage's force tolerance (0: by its stability limit, "
       "as under dynamics)"},
      {"numerics.inertial_number", Kind::number, "0.1", 0, 100, true, false, "",
       "loading rate: largest strain rate = I sqrt(sigma_v/rho_s) / mean L"},
      {"numerics.servo_band", Kind::number, "0.05", 0, 1, true, false, "",
       "relative stress error at which the servo runs at full rate"},
      {"numerics.servo_tolerance", Kind::number, "0.01", 0, 0.5, true, false, "",
       "stage converged: |sigma_yy / target - 1| below this"},
      {"numerics.max_unbalanced_force_ratio", Kind::number, "0.01", 0, 1, true, false, "",
       "stage converged: mean |F| / (target x mean L) below this"},
      {"numerics.max_kinetic_energy_ratio", Kind::number, "1e-6", 0, 1, true, false, "",
       "stage converged: kinetic energy / (target x cell area) below this"},
      {"numerics.max_void_ratio_drift", Kind::number, "1e-4", 0, 1, true, false, "",
       "fire: stage converged when also the relative change of e over the last drift_window steps is below this"},
      {"numerics.drift_window", Kind::integer, "1000", 1, 1e9, false, false, "",
       "fire: steps over which the void ratio's drift is measured (a multiple of check_every)"},
      {"numerics.max_steps_per_stage", Kind::integer, "200000", 1, 1e12, false, false, "",
       "step budget of a stage (reported as not converged when spent; a --restart may change it)"},
      {"numerics.min_steps_per_stage", Kind::integer, "2000", 0, 1e12, false, false, "",
       "least steps of a stage"},
      {"numerics.check_every", Kind::integer, "200", 1, 1e9, false, false, "",
       "steps between convergence checks"},
      {"numerics.quadrature_reference_panels", Kind::integer,
       "4096 (pieces), max(256, 16 x panels) (panels)", 16, 65536, false, false, "",
       "panels per face of the reference that each stage's quadrature-error estimate is "
       "measured against (docs/numerics.md, \"Quadrature error\")"},
      {"numerics.checkpoint_every_s", Kind::number, "300", 1, 1e7, false, false, "",
       "wall seconds between checkpoints (also after each stage and on Ctrl-C)"},
      // output
      {"output.snapshots", Kind::text, "all", 0, 0, false, false, choice_names<Snapshots>(),
       "configuration at the end of every stage into results.h5 (and results.xdmf)"},
      {"output.pictures", Kind::text, "ends", 0, 0, false, false, choice_names<Pictures>(),
       "PNG pictures of the configuration: first and last stage, every stage, none"},
      {"output.picture_stages", Kind::numbers, "-", 1, 1e6, false, false, "",
       "stage numbers (from 1) to picture, instead of output.pictures"},
      {"output.plots", Kind::boolean, "true", 0, 0, false, false, "", "e_logp.png and pictures"},
      {"output.experimental_csv", Kind::text, "-", 0, 0, false, false, "",
       "measured points to plot: columns sigma_v_kPa, void_ratio"},
  };
  return keys;
}

const Key* find_key(std::string_view path) {
  for (const auto& k : schema()) {
    if (path == k.path) return &k;
  }
  return nullptr;
}

size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// Every section of the schema (each prefix of a key's path before a dot), once each.
const std::vector<std::string>& schema_sections() {
  static const std::vector<std::string> sections = [] {
    std::vector<std::string> v;
    for (const auto& k : schema()) {
      const std::string_view kp = k.path;
      for (auto d = kp.find('.'); d != std::string_view::npos; d = kp.find('.', d + 1)) {
        const std::string name(kp.substr(0, d));
        if (std::find(v.begin(), v.end(), name) == v.end()) v.push_back(name);
      }
    }
    return v;
  }();
  return sections;
}

// The schema's name closest to `path` (of a section, or of a key), when it is close enough
// to be the one meant (at most a third of the name's letters differ, and at least 2); else
// nothing.
std::optional<std::string> closest_name(std::string_view path, bool section) {
  std::vector<std::string> keys;
  if (!section) {
    for (const auto& k : schema()) keys.emplace_back(k.path);
  }
  const std::vector<std::string>& names = section ? schema_sections() : keys;
  std::string best;
  size_t best_d = SIZE_MAX;
  const auto dot = path.rfind('.');
  const std::string_view leaf = dot == std::string_view::npos ? path : path.substr(dot + 1);
  for (const std::string_view kp : names) {
    const auto kd = kp.rfind('.');
    const std::string_view kleaf = kd == std::string_view::npos ? kp : kp.substr(kd + 1);
    const size_t d = std::min(edit_distance(path, kp), edit_distance(leaf, kleaf) + 1);
    if (d < best_d) {
      best_d = d;
      best = kp;
    }
  }
  if (best_d > std::max<size_t>(2, leaf.size() / 3)) return std::nullopt;
  return best;
}

// What a misspelt name could have been: the closest one, or else every name allowed in its
// place (the sections at the top level, the keys of the section it sits in).
std::string unknown_name_hint(std::string_view path, bool section) {
  if (auto best = closest_name(path, section)) return fmt::format("did you mean '{}'?", *best);
  const auto dot = path.rfind('.');
  const std::string parent = dot == std::string_view::npos ? "" : std::string(path.substr(0, dot));
  std::vector<std::string> names;
  for (const auto& k : schema()) {
    const std::string_view kp = k.path;
    std::string_view rest = kp;
    if (!parent.empty()) {
      if (!kp.starts_with(parent + ".")) continue;
      rest = kp.substr(parent.size() + 1);
    }
    const std::string name(rest.substr(0, rest.find('.')));
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  }
  if (parent.empty()) {
    return fmt::format("allowed at the top level: {}; see docs/cases.md", fmt::join(names, ", "));
  }
  return fmt::format("[{}] takes {}; see docs/cases.md", parent, fmt::join(names, ", "));
}

std::string range_text(const Key& k) {
  if (k.kind == Kind::text) {
    if (k.choices.empty()) return "text";
    std::string c = k.choices;
    for (size_t p; (p = c.find('|')) != std::string::npos;) c.replace(p, 1, ", ");
    return "one of " + c;
  }
  if (k.kind == Kind::boolean) return "true or false";
  const std::string lo = std::isinf(k.lo) ? "-inf" : fmt::format("{:g}", k.lo);
  const std::string hi = std::isinf(k.hi) ? "inf" : fmt::format("{:g}", k.hi);
  return fmt::format("{}{}, {}{}", k.lo_open ? "(" : "[", lo, hi, k.hi_open ? ")" : "]");
}

std::string where(const std::string& file, const toml::source_region& src) {
  return fmt::format("{}:{}:{}", file, src.begin.line, src.begin.column);
}

// Reads one variant. In discovery mode (choice empty) an array where a scalar belongs is
// recorded as a sweep and its first element used; otherwise `choice` picks the element.
class Reader {
 public:
  Reader(const toml::table& root, std::string file, const std::map<std::string, size_t>& choice)
      : root_(root), file_(std::move(file)), choice_(choice) {}

  std::vector<std::pair<std::string, const toml::array*>> sweeps;  // in order found

  bool has(const std::string& path) const { return lookup(path) != nullptr; }
  // True when the file gives a list of values for a scalar key.
  bool swept(const std::string& path) const {
    const toml::node* n = lookup(path);
    return n && n->is_array() && key(path).kind != Kind::numbers;
  }

  std::optional<double> number(const std::string& path) {
    const toml::node* n = resolve(path);
    if (!n) return std::nullopt;
    const Key& k = key(path);
    const double v = as_number(*n, path, "expected a number");
    if (k.kind == Kind::integer && v != std::floor(v)) {
      fail(*n, path, fmt::format("expected a whole number, got {}", v));
    }
    check_range(*n, path, k, v);
    return v;
  }
  double number(const std::string& path, double fallback) {
    return number(path).value_or(fallback);
  }
  // The number the file gives, or the schema's default.
  double value(const std::string& path) {
    if (auto v = number(path)) return *v;
    const Key& k = key(path);
    char* end = nullptr;
    const double d = std::strtod(k.default_text, &end);
    if (end == k.default_text || *end != '\0') {
      throw std::logic_error("case reader: the schema's default of " + path + " is not a number");
    }
    return d;
  }
  // The choice the file gives, or the schema's default, as its enum (spec.hpp).
  template <class E>
  E choice(const std::string& path) {
    const std::string s = text(path).value_or(key(path).default_text);
    for (const auto& c : Choices<E>::list) {
      if (s == c.name) return c.value;
    }
    throw std::logic_error("case reader: " + path + ": no choice named " + s);
  }
  const char* default_text(const std::string& path) const { return key(path).default_text; }
  // The boolean the file gives, or the schema's default.
  bool flag(const std::string& path) {
    const std::string d = key(path).default_text;
    if (d != "true" && d != "false") {
      throw std::logic_error("case reader: the schema's default of " + path + " is not a boolean");
    }
    return boolean(path, d == "true");
  }
  std::optional<std::string> text(const std::string& path) {
    const toml::node* n = resolve(path);
    if (!n) return std::nullopt;
    const Key& k = key(path);
    auto s = n->value_exact<std::string>();
    if (!s) fail(*n, path, fmt::format("expected a string, got {}", type_name(*n)));
    if (!k.choices.empty()) {
      bool ok = false;
      std::stringstream list(k.choices);
      for (std::string c; std::getline(list, c, '|');) ok = ok || c == *s;
      if (!ok) fail(*n, path, fmt::format("'{}' is not allowed: {}", *s, range_text(k)));
    }
    return *s;
  }
  std::string text(const std::string& path, const std::string& fallback) {
    return text(path).value_or(fallback);
  }
  bool boolean(const std::string& path, bool fallback) {
    const toml::node* n = resolve(path);
    if (!n) return fallback;
    auto b = n->value_exact<bool>();
    if (!b) fail(*n, path, fmt::format("expected true or false, got {}", type_name(*n)));
    return *b;
  }
  // With `element_places`, "file:line:column: key" of each element too.
  std::optional<std::vector<double>> numbers(const std::string& path,
                                             std::vector<std::string>* element_places = nullptr) {
    const toml::node* n = resolve(path);
    if (!n) return std::nullopt;
    const Key& k = key(path);
    const toml::array* a = n->as_array();
    if (!a) fail(*n, path, fmt::format("expected a list of numbers, got {}", type_name(*n)));
    std::vector<double> out;
    for (const auto& e : *a) {
      const double v = as_number(e, path, "expected numbers in the list");
      check_range(e, path, k, v);
      out.push_back(v);
      if (element_places) element_places->push_back(where(file_, e.source()) + ": " + path);
    }
    return out;
  }
  [[noreturn]] void fail_at(const std::string& path, const std::string& what) const {
    if (const toml::node* n = lookup(path)) fail(*n, path, what);
    throw InputError(fmt::format("{}: {}: {}", file_, path, what));
  }
  [[noreturn]] void fail(const toml::node& n, const std::string& path,
                         const std::string& what) const {
    throw InputError(fmt::format("{}: {}: {}", where(file_, n.source()), path, what));
  }
  const std::string& file() const { return file_; }
  // Where each key read so far stands ("file:line:column" of its value, the chosen one of a
  // sweep).
  const std::map<std::string, std::string>& places() const { return places_; }
  std::string place_of(const std::string& path) const { return key_place(places_, file_, path); }

 private:
  const Key& key(const std::string& path) const {
    const Key* k = find_key(path);
    if (!k) throw std::logic_error("case reader: key missing from the schema: " + path);
    return *k;
  }
  const toml::node* lookup(const std::string& path) const { return root_.at_path(path).node(); }
  // The node for a key, with the sweep resolved.
  const toml::node* resolve(const std::string& path) {
    const toml::node* n = lookup(path);
    if (!n) return nullptr;
    const Key& k = key(path);
    const toml::array* a = n->as_array();
    const bool sweep = a && (k.kind != Kind::numbers || (!a->empty() && (*a)[0].is_array()));
    if (!sweep) {
      places_[path] = where(file_, n->source());
      return n;
    }
    if (a->empty()) fail(*n, path, "an empty list of values to sweep");
    if (k.kind == Kind::numbers) {
      for (const auto& e : *a) {
        if (!e.is_array()) fail(e, path, "a sweep of lists must hold only lists");
      }
    }
    auto it = choice_.find(path);
    if (it == choice_.end()) sweeps.emplace_back(path, a);
    const toml::node* chosen = &(*a)[it == choice_.end() ? 0 : it->second];
    places_[path] = where(file_, chosen->source());
    return chosen;
  }
  // An integer or a float as a double; else an error starting with `expected`.
  double as_number(const toml::node& n, const std::string& path, const char* expected) const {
    if (auto i = n.value_exact<int64_t>()) return static_cast<double>(*i);
    if (auto d = n.value_exact<double>()) return *d;
    fail(n, path, fmt::format("{}, got {}", expected, type_name(n)));
  }
  void check_range(const toml::node& n, const std::string& path, const Key& k, double v) const {
    const bool low = k.lo_open ? v <= k.lo : v < k.lo;
    const bool high = k.hi_open ? v >= k.hi : v > k.hi;
    if (!std::isfinite(v) || low || high) {
      fail(n, path, fmt::format("{} is out of range: allowed {}", v, range_text(k)));
    }
  }
  static std::string type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string:
        return "a string";
      case toml::node_type::integer:
      case toml::node_type::floating_point:
        return "a number";
      case toml::node_type::boolean:
        return "a boolean";
      case toml::node_type::array:
        return "a list";
      case toml::node_type::table:
        return "a table";
      default:
        return "a date or time";
    }
  }
  const toml::table& root_;
  std::string file_;
  const std::map<std::string, size_t>& choice_;
  std::map<std::string, std::string> places_;
};

// Every key in the file must be in the schema: else the closest valid name.
void check_known_keys(const toml::table& t, const std::string& prefix, const std::string& file) {
  for (const auto& [k, node] : t) {
    const std::string path =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = node.as_table()) {
      const auto& sections = schema_sections();
      if (std::find(sections.begin(), sections.end(), path) == sections.end()) {
        throw InputError(fmt::format("{}: unknown section [{}] ({})", where(file, node.source()),
                                     path, unknown_name_hint(path, true)));
      }
      check_known_keys(*sub, path, file);
    } else if (!find_key(path)) {
      throw InputError(fmt::format("{}: unknown key '{}' ({})", where(file, k.source()), path,
                                   unknown_name_hint(path, false)));
    }
  }
}

std::string value_text(const toml::node& n) {
  if (auto s = n.value_exact<std::string>()) return *s;
  if (auto i = n.value_exact<int64_t>()) return std::to_string(*i);
  // Shortest round trip: values that differ are different variants, however close.
  if (auto d = n.value_exact<double>()) return fmt::format("{}", *d);
  if (auto b = n.value_exact<bool>()) return *b ? "true" : "false";
  if (const toml::array* a = n.as_array()) {
    std::string out;
    for (const auto& e : *a) out += (out.empty() ? "" : "-") + value_text(e);
    return out;
  }
  return "?";
}

void reject_unused(Reader& r, const std::string& path, const std::string& why) {
  if (r.has(path)) r.fail_at(path, fmt::format("not used {}", why));
}
void reject_unused(Reader& r, std::initializer_list<const char*> paths, const std::string& why) {
  for (const char* p : paths) reject_unused(r, p, why);
}

// The surface: a charge (given, or from the CEC) or a potential.
void read_surface(Reader& r, ClaySpec& clay) {
  clay.specific_surface_m2_per_g = r.value("clay.specific_surface_m2_per_g");
  clay.cec_meq_per_g = r.value("clay.cec_meq_per_g");
  const auto sigma = r.number("clay.surface_charge_c_per_m2");
  const auto psi = r.number("clay.surface_potential_mv");
  if (sigma && r.has("clay.cec_meq_per_g")) {
    r.fail_at("clay.surface_charge_c_per_m2",
              "give the surface charge or the CEC, not both (the CEC sets the charge)");
  }
  if (psi && (sigma || r.has("clay.cec_meq_per_g"))) {
    r.fail_at("clay.surface_potential_mv",
              "a constant surface potential excludes a surface charge or CEC");
  }
  if (sigma) clay.surface_charge_c_per_m2 = *sigma;
  if (psi) {
    if (*psi == 0.0) r.fail_at("clay.surface_potential_mv", "must be nonzero");
    clay.surface_potential_mv = *psi;
  }
}

// The thickness: given (and checked against 2 / (rho_s S)), or 2 / (rho_s S).
void read_thickness(Reader& r, ClaySpec& clay) {
  clay.solid_density_kg_per_m3 = r.value("clay.solid_density_kg_per_m3");
  const double t_bolt = 2.0 / (clay.solid_density_kg_per_m3 * clay.specific_surface_m2_per_g * 1e3);
  const Consistency consistency = r.choice<Consistency>("clay.consistency");
  clay.thickness_m = t_bolt;
  if (auto t_nm = r.number("clay.thickness_nm")) {
    clay.thickness_m = *t_nm * 1e-9;
    const double mismatch = std::abs(clay.thickness_m / t_bolt - 1.0);
    if (consistency == Consistency::check && mismatch > 0.05) {
      r.fail_at("clay.thickness_nm",
                fmt::format("{:g} nm disagrees with 2 / (rho_s S) = {:.4g} nm by {:.0f} % "
                            "(allowed 5 %); set clay.consistency = \"thickness\" or "
                            "\"specific_surface\" to say which one wins",
                            *t_nm, t_bolt * 1e9, 100 * mismatch));
    }
    if (consistency == Consistency::specific_surface) clay.thickness_m = t_bolt;
  }
}

// The platelet lengths: each distribution's parameters, and none of the others'.
void read_lengths(Reader& r, ClaySpec& clay) {
  const double t = clay.thickness_m;
  clay.length_distribution = r.choice<LengthShape>("clay.length_distribution");
  const std::string ld(name(clay.length_distribution));
  auto need = [&](const std::string& path) {
    auto v = r.number(path);
    if (!v) r.fail_at("clay.length_distribution", fmt::format("'{}' needs {}", ld, path));
    return *v * 1e-9;
  };
  const std::string why = fmt::format("with length_distribution = '{}'", ld);
  switch (clay.length_distribution) {
    case LengthShape::fixed:
      clay.length_a_m = need("clay.length_nm");
      reject_unused(r, {"clay.length_min_nm", "clay.length_max_nm", "clay.length_mean_nm",
                        "clay.length_sd_nm", "clay.length_median_nm", "clay.length_log_sd"},
                    why);
      return;
    case LengthShape::uniform:
      clay.length_a_m = r.number("clay.length_min_nm", 20.0 * t * 1e9) * 1e-9;
      clay.length_b_m = r.number("clay.length_max_nm", 50.0 * t * 1e9) * 1e-9;
      if (clay.length_b_m < clay.length_a_m) {
        r.fail_at("clay.length_max_nm", "must not be below clay.length_min_nm");
      }
      reject_unused(r, {"clay.length_nm", "clay.length_mean_nm", "clay.length_sd_nm",
                        "clay.length_median_nm", "clay.length_log_sd"},
                    why);
      return;
    case LengthShape::normal:
      clay.length_a_m = need("clay.length_mean_nm");
      clay.length_b_m = need("clay.length_sd_nm");
      reject_unused(r, {"clay.length_nm", "clay.length_median_nm", "clay.length_log_sd"}, why);
      break;
    case LengthShape::lognormal: {
      clay.length_a_m = need("clay.length_median_nm");
      auto s = r.number("clay.length_log_sd");
      if (!s) r.fail_at("clay.length_distribution", "'lognormal' needs clay.length_log_sd");
      clay.length_b_m = *s;
      reject_unused(r, {"clay.length_nm", "clay.length_mean_nm", "clay.length_sd_nm"}, why);
      break;
    }
  }
  // normal, lognormal: truncated to [length_min, length_max]
  clay.length_min_m = r.number("clay.length_min_nm", t * 1e9) * 1e-9;
  clay.length_max_m = r.number("clay.length_max_nm", 1e5) * 1e-9;
}

void read_fluid(Reader& r, FluidSpec& f) {
  f.electrolyte = r.text("fluid.electrolyte", r.default_text("fluid.electrolyte"));
  f.concentration_mol_per_l = r.value("fluid.concentration_mol_per_l");
  f.eps_r = r.value("fluid.eps_r");
  f.temperature_k = r.value("fluid.temperature_k");
  if (f.electrolyte.find(':') != std::string::npos && r.has("fluid.concentration_mol_per_l")) {
    r.fail_at("fluid.concentration_mol_per_l",
              "not used: the electrolyte lists its own concentrations");
  }
}

// The law and its quadrature, and the settings that would do nothing with them (unless the key
// that makes them act is swept).
void read_double_layer(Reader& r, DoubleLayerSpec& dl) {
  dl.law = r.choice<Law>("double_layer.law");
  if (dl.law == Law::fit) {
    auto f = r.text("double_layer.fit");
    if (!f) r.fail_at("double_layer.law", "law = \"fit\" needs double_layer.fit = \"u = ...\"");
    dl.fit = *f;
  } else if (!r.swept("double_layer.law")) {
    reject_unused(r, "double_layer.fit", "unless law = \"fit\"");
  }
  dl.panels = static_cast<int>(r.value("double_layer.panels"));
  dl.quadrature = r.choice<dem::DoubleLayer::Quadrature>("double_layer.quadrature");
  if (dl.law == Law::none && !r.swept("double_layer.law")) {
    reject_unused(r,
                  {"double_layer.panels", "double_layer.quadrature",
                   "double_layer.cutoff_pressure_fraction", "double_layer.floor_half_gap_nm",
                   "numerics.double_layer_max_interval",
                   "numerics.double_layer_hold_force_fraction",
                   "numerics.quadrature_reference_panels"},
                  "with double_layer.law = \"none\"");
  } else if (dl.quadrature == dem::DoubleLayer::Quadrature::pieces &&
             !r.swept("double_layer.quadrature")) {
    reject_unused(r, "double_layer.panels", "with quadrature = \"pieces\" (the exact rule)");
  }
  dl.cutoff_pressure_fraction = r.value("double_layer.cutoff_pressure_fraction");
  dl.pair = r.choice<dem::DoubleLayer::Pair>("double_layer.pair");
  if (dl.pair == dem::DoubleLayer::Pair::kernel && !r.swept("double_layer.pair")) {
    if (dl.law != Law::pb && !r.swept("double_layer.law")) {
      r.fail_at("double_layer.pair",
                "pair = \"kernel\" is built on the exact PB law and 2D PB solves: it needs "
                "law = \"pb\"");
    }
  }
  dl.kernel_piece_points = static_cast<int>(r.value("double_layer.kernel_piece_points"));
  if ((dl.pair != dem::DoubleLayer::Pair::kernel && !r.swept("double_layer.pair")) ||
      (dl.quadrature != dem::DoubleLayer::Quadrature::pieces &&
       !r.swept("double_layer.quadrature"))) {
    reject_unused(r, "double_layer.kernel_piece_points",
                  "unless pair = \"kernel\" and quadrature = \"pieces\"");
  }
}

// Stern layer and adsorption: off unless given; each setting needs the one that makes it act
// (adsorption needs no layer: without one the ions sit at the surface).
void read_stern(Reader& r, SternSpec& st) {
  st.thickness_m = r.number("stern.thickness_nm", 0.0) * 1e-9;
  if (st.thickness_m > 0.0) {
    const auto eps = r.number("stern.eps_r");
    if (!eps) {
      r.fail_at("stern.thickness_nm", "a Stern layer needs stern.eps_r (its permittivity, 1..100)");
    }
    st.eps_r = *eps;
  } else if (!r.swept("stern.thickness_nm")) {
    reject_unused(r, "stern.eps_r", "without a Stern layer (stern.thickness_nm > 0)");
  } else {
    st.eps_r = r.number("stern.eps_r", 0.0);
  }
  st.sites_per_m2 = r.number("stern.sites_per_nm2", 0.0) * 1e18;
  if (st.sites_per_m2 > 0.0) {
    const auto phi = r.number("stern.adsorption_kt");
    if (!phi) r.fail_at("stern.sites_per_nm2", "adsorption needs stern.adsorption_kt (Phi / kT)");
    st.adsorption_kt = *phi;
    st.ion = r.text("stern.ion", "");
  } else if (!r.swept("stern.sites_per_nm2")) {
    reject_unused(r, {"stern.adsorption_kt", "stern.ion"},
                  "without adsorption (stern.sites_per_nm2 > 0)");
  } else {
    st.adsorption_kt = r.number("stern.adsorption_kt", 0.0);
    st.ion = r.text("stern.ion", "");
  }
}

// The floor below which the pressure is held: 0.05 nm of diffuse layer at least beyond the
// Stern layer; with van der Waals half the minimum separation, 0.15 nm by default (one water
// layer between the faces).
void read_floor(Reader& r, DoubleLayerSpec& dl, const SternSpec& st) {
  dl.hamaker_j = r.number("double_layer.hamaker_j", 0.0);
  if (dl.pair == dem::DoubleLayer::Pair::kernel && (dl.hamaker_j > 0.0 || st.thickness_m > 0.0 ||
                                                    st.sites_per_m2 > 0.0)) {
    r.fail_at("double_layer.pair",
              "pair = \"kernel\" calibrates on the 2D PB solver, which has no Stern layer, "
              "adsorption or van der Waals: leave those out, or use pair = \"local-gap\"");
  }
  const double floor_min_nm = 0.05 + st.thickness_m * 1e9;
  dl.floor_half_gap_m = r.number("double_layer.floor_half_gap_nm",
                                 (dl.hamaker_j > 0.0 ? 0.15 : 0.05) + st.thickness_m * 1e9) *
                        1e-9;
  if (dl.floor_half_gap_m < floor_min_nm * 1e-9 * (1 - 1e-12)) {
    r.fail_at("double_layer.floor_half_gap_nm",
              fmt::format("must be at least {:.6g} nm: 0.05 nm of diffuse layer beyond the Stern "
                          "layer",
                          floor_min_nm));
  }
}

void read_contact(Reader& r, ContactSpec& c) {
  c.normal_stiffness_pa = r.value("contact.normal_stiffness_pa");
  // A fixed kn given alone switches the stress-proportional stiffness off; both is a conflict.
  c.stiffness_to_stress = r.has("contact.normal_stiffness_pa")
                              ? r.number("contact.stiffness_to_stress", 0.0)
                              : r.value("contact.stiffness_to_stress");
  if (r.has("contact.normal_stiffness_pa") && c.stiffness_to_stress > 0.0) {
    r.fail_at("contact.stiffness_to_stress",
              "give a fixed contact.normal_stiffness_pa or a stiffness_to_stress, not both");
  }
  c.tangential_to_normal = r.value("contact.tangential_to_normal");
  c.friction = r.value("contact.friction");
  c.damping_ratio = r.value("contact.damping_ratio");
}

// The sample: each generation's settings, and none of the others'.
void read_sample(Reader& r, SampleSpec& s, const ClaySpec& clay, const std::string& dir) {
  s.generation = r.choice<Generation>("sample.generation");
  s.platelets = static_cast<int>(r.value("sample.platelets"));
  s.platelets_given = r.has("sample.platelets");
  s.seed = static_cast<unsigned>(r.value("sample.seed"));
  const std::string gen_why = fmt::format("with generation = '{}'", name(s.generation));
  if (s.generation == Generation::random) {
    s.initial_void_ratio = r.number("sample.initial_void_ratio", 0.0);
    s.clearance_m = r.number("sample.clearance_nm", 0.0) * 1e-9;
    s.orientation = r.choice<Orientation>("sample.orientation");
    s.mean_angle_rad = r.value("sample.mean_angle_deg") * M_PI / 180.0;
    s.spread_rad = r.value("sample.spread_deg") * M_PI / 180.0;
    if (s.orientation == Orientation::isotropic) {
      reject_unused(r, {"sample.mean_angle_deg", "sample.spread_deg"},
                    "with orientation = 'isotropic'");
    }
  } else {
    reject_unused(r, {"sample.initial_void_ratio", "sample.clearance_nm", "sample.orientation",
                      "sample.mean_angle_deg", "sample.spread_deg"},
                  gen_why);
  }
  if (s.generation == Generation::csv) {
    auto f = r.text("sample.file");
    if (!f) r.fail_at("sample.generation", "generation = 'csv' needs sample.file");
    s.file = (std::filesystem::path(dir) / *f).string();
    if (!std::filesystem::exists(s.file)) {
      r.fail_at("sample.file", fmt::format("{}: no such file", s.file));
    }
    auto w = r.number("sample.width_nm"), h = r.number("sample.height_nm");
    if (!w || !h) r.fail_at("sample.file", "a CSV sample needs sample.width_nm and height_nm");
    s.width_m = *w * 1e-9;
    s.height_m = *h * 1e-9;
    reject_unused(r, "sample.platelets", "with generation = 'csv' (the file sets the count)");
    reject_unused(r, "sample.seed", "with generation = 'csv' (the file places the platelets)");
    reject_unused(r, {"clay.length_distribution", "clay.length_nm", "clay.length_min_nm",
                      "clay.length_max_nm", "clay.length_mean_nm", "clay.length_sd_nm",
                      "clay.length_median_nm", "clay.length_log_sd"},
                  "with generation = 'csv' (the file sets the lengths)");
  } else {
    reject_unused(r, {"sample.file", "sample.width_nm", "sample.height_nm"}, gen_why);
  }
  if (s.generation == Generation::stack) {
    s.stack_columns = static_cast<int>(r.value("sample.stack_columns"));
    if (clay.length_distribution != LengthShape::fixed) {
      r.fail_at("clay.length_distribution",
                "a parallel stack needs length_distribution = \"fixed\"");
    }
  } else {
    reject_unused(r, "sample.stack_columns", gen_why);
  }
}

// The stages: a list, or a geometric series; then any unloading stages.
void read_loading(Reader& r, CaseSpec& c) {
  if (auto list = r.numbers("loading.stages_kpa", &c.stage_places)) {
    reject_unused(r, {"loading.first_kpa", "loading.last_kpa", "loading.factor"},
                  "with loading.stages_kpa (give the list or the series)");
    if (list->empty()) r.fail_at("loading.stages_kpa", "needs at least one stage");
    for (double v : *list) c.stages_pa.push_back(v * 1e3);
  } else {
    auto first = r.number("loading.first_kpa"), last = r.number("loading.last_kpa");
    if (!first || !last) {
      throw InputError(fmt::format(
          "{}: [loading] needs stages_kpa = [...] or first_kpa, last_kpa (and factor)", r.file()));
    }
    const double factor = r.value("loading.factor");
    if (*last < *first) r.fail_at("loading.last_kpa", "must not be below first_kpa");
    for (double v = *first; v <= *last * (1 + 1e-9); v *= factor) {
      if (c.stages_pa.size() >= 200) r.fail_at("loading.factor", "more than 200 stages");
      // The lowest stage is first_kpa's; any other is too high for last_kpa's sake.
      c.stage_places.push_back(
          r.place_of(c.stages_pa.empty() ? "loading.first_kpa" : "loading.last_kpa"));
      c.stages_pa.push_back(v * 1e3);
    }
    if (c.stages_pa.size() > 200) r.fail_at("loading.factor", "more than 200 stages");
  }
  const size_t loading_stages = c.stage_places.size();
  if (auto un = r.numbers("loading.unload_kpa", &c.stage_places)) {
    // Each below the one before (the last loading stage first): a larger value is reloading,
    // which stages_kpa can say in so many words; here it is a typo.
    for (size_t k = 0; k < un->size(); ++k) {
      const double v = (*un)[k];
      if (!c.stages_pa.empty() && !(v * 1e3 < c.stages_pa.back())) {
        throw InputError(fmt::format(
            "{}: {:g} kPa is not below the stage before it ({:g} kPa); unloading stages "
            "decrease (to unload and reload, list every stage in stages_kpa)",
            c.stage_places[loading_stages + k], v, c.stages_pa.back() / 1e3));
      }
      c.stages_pa.push_back(v * 1e3);
    }
  }
}

void read_numerics(Reader& r, NumericsSpec& n) {
  n.threads = static_cast<int>(r.number("numerics.threads", 0));
  n.solver = r.choice<dem::Solver>("numerics.solver");
  // Settings of the other solver would do nothing (unless the solver is swept).
  if (!r.swept("numerics.solver")) {
    if (n.solver == dem::Solver::fire) {
      reject_unused(r,
                    {"numerics.mass_scale", "numerics.damping", "numerics.damping_coefficient",
                     "numerics.max_kinetic_energy_ratio"},
                    "with solver = \"fire\" (it scales each platelet's mass itself, has no "
                    "damping and checks balance, not kinetic energy)");
    } else {
      reject_unused(r,
                    {"numerics.max_void_ratio_drift", "numerics.drift_window",
                     "numerics.double_layer_hold_force_fraction", "numerics.fire_masses"},
                    "with solver = \"dynamics\" (a fire setting)");
    }
  }
  n.fire_masses = r.choice<dem::FireMasses>("numerics.fire_masses");
  n.time_step_factor = r.value("numerics.time_step_factor");
  n.mass_scale = r.value("numerics.mass_scale");
  n.damping = r.choice<dem::Damping>("numerics.damping");
  n.damping_coefficient = n.damping == dem::Damping::local
                              ? r.value("numerics.damping_coefficient")
                              : r.number("numerics.damping_coefficient", 0.0);
  if (n.damping == dem::Damping::none && !r.swept("numerics.damping")) {
    reject_unused(r, "numerics.damping_coefficient", "with damping = \"none\"");
  }
  if (n.damping == dem::Damping::local && n.damping_coefficient >= 1.0) {
    r.fail_at("numerics.damping_coefficient", "local damping needs alpha in [0, 1)");
  }
  n.double_layer_max_interval = static_cast<int>(r.value("numerics.double_layer_max_interval"));
  n.double_layer_hold_force_fraction = r.value("numerics.double_layer_hold_force_fraction");
  dem::StageControl& st = n.stage;
  st.inertial_number = r.value("numerics.inertial_number");
  st.servo_band = r.value("numerics.servo_band");
  st.servo_tolerance = r.value("numerics.servo_tolerance");
  st.max_unbalanced_force_ratio = r.value("numerics.max_unbalanced_force_ratio");
  st.max_kinetic_energy_ratio = r.value("numerics.max_kinetic_energy_ratio");
  st.max_void_ratio_drift = r.value("numerics.max_void_ratio_drift");
  st.drift_window = static_cast<long>(r.value("numerics.drift_window"));
  st.max_steps = static_cast<long>(r.value("numerics.max_steps_per_stage"));
  st.min_steps = static_cast<long>(r.value("numerics.min_steps_per_stage"));
  st.check_every = static_cast<long>(r.value("numerics.check_every"));
  st.quadrature_reference_panels =
      static_cast<int>(r.number("numerics.quadrature_reference_panels", 0));
  n.checkpoint_every_s = r.value("numerics.checkpoint_every_s");
  if (st.min_steps > st.max_steps) {
    r.fail_at("numerics.min_steps_per_stage", "exceeds max_steps_per_stage");
  }
}

void read_output(Reader& r, OutputSpec& o, size_t stages, const std::string& dir) {
  o.snapshots = r.choice<Snapshots>("output.snapshots");
  o.pictures = r.choice<Pictures>("output.pictures");
  o.plots = r.flag("output.plots");
  if (auto e = r.text("output.experimental_csv")) {
    o.experimental_csv = (std::filesystem::path(dir) / *e).string();
    if (!std::filesystem::exists(o.experimental_csv)) {
      r.fail_at("output.experimental_csv", fmt::format("{}: no such file", o.experimental_csv));
    }
    // Read it now: a bad row is an error before anything runs (file:line:column).
    const auto t = io::read_csv(o.experimental_csv);
    const int cs = t.column("sigma_v_kPa"), ce = t.column("void_ratio");
    for (const auto& row : t.rows) {
      if (!(t.number(row, cs) > 0.0)) t.fail(row, cs, "must be a positive stress (kPa)");
      if (!(t.number(row, ce) >= 0.0)) t.fail(row, ce, "must be a void ratio >= 0");
    }
  }
  if (auto list = r.numbers("output.picture_stages")) {
    for (double k : *list) {
      if (k != std::floor(k) || k > static_cast<double>(stages)) {
        r.fail_at("output.picture_stages",
                  fmt::format("{:g} is not a stage number (1 to {})", k, stages));
      }
      o.picture_stages.push_back(static_cast<int>(k));
    }
    if (r.has("output.pictures")) {
      r.fail_at("output.picture_stages",
                "give output.pictures or output.picture_stages, not both (the stages list "
                "chooses the pictures itself)");
    }
  }
  // Pictures are plots: without plots none is drawn.
  if (!o.plots && !r.swept("output.plots")) {
    if (o.pictures != Pictures::none && r.has("output.pictures")) {
      r.fail_at("output.pictures", "draws nothing with output.plots = false");
    }
    reject_unused(r, "output.picture_stages", "with output.plots = false");
  }
}

CaseSpec read_variant(Reader& r, const std::string& dir) {
  CaseSpec c;
  c.directory = dir;
  c.file = r.file();
  c.title = r.text("title", std::filesystem::path(dir).filename().string());
  if (c.title.empty()) c.title = std::filesystem::absolute(dir).parent_path().filename().string();
  read_surface(r, c.clay);
  read_thickness(r, c.clay);
  read_lengths(r, c.clay);
  read_fluid(r, c.fluid);
  read_double_layer(r, c.double_layer);
  read_stern(r, c.stern);
  read_floor(r, c.double_layer, c.stern);
  read_contact(r, c.contact);
  read_sample(r, c.sample, c.clay, dir);
  read_loading(r, c);
  read_numerics(r, c.numerics);
  // A reference no finer than the panels would measure its own error, not the rule's.
  const int reference = c.numerics.stage.quadrature_reference_panels;
  if (c.double_layer.pair == dem::DoubleLayer::Pair::kernel &&
      c.double_layer.quadrature == dem::DoubleLayer::Quadrature::pieces &&
      !r.swept("double_layer.pair") && !r.swept("double_layer.quadrature")) {
    reject_unused(r, "numerics.quadrature_reference_panels",
                  "with the kernel's pieces rule (its reference is itself at 4 times "
                  "kernel_piece_points)");
  }
  if (reference > 0 && c.double_layer.quadrature == dem::DoubleLayer::Quadrature::panels &&
      reference <= c.double_layer.panels) {
    r.fail_at("numerics.quadrature_reference_panels",
              fmt::format("{} panels is no finer than the rule's own {} (double_layer.panels); "
                          "give more",
                          reference, c.double_layer.panels));
  }
  read_output(r, c.output, c.stages_pa.size(), dir);
  c.places = r.places();
  return c;
}

}  // namespace

// toml++ parses nested tables, arrays and dotted keys by recursion: a file of 40000 key parts
// overflowed the stack. Before parsing, outside strings and comments: at most 64 levels of
// [ and { and at most 64 dots in one line.
void check_nesting(const std::string& text, const std::string& file) {
  constexpr int kMax = 64;
  int depth = 0, dots = 0, line = 1;
  char quote = 0;
  bool comment = false;
  for (size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if (c == '\n') {
      ++line;
      dots = 0;
      comment = false;
      continue;
    }
    if (comment) continue;
    if (quote) {
      if (c == '\\' && quote == '"') {
        ++k;
      } else if (c == quote) {
        quote = 0;
      }
      continue;
    }
    if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#') {
      comment = true;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      depth = std::max(0, depth - 1);
    } else if (c == '.') {
      ++dots;
    }
    if (depth > kMax || dots > kMax) {
      throw InputError(fmt::format("{}:{}: nested or dotted more than {} levels deep", file, line,
                                   kMax));
    }
  }
}

std::vector<CaseSpec> load_case(const std::string& directory) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(directory, ec)) {
    throw InputError(fmt::format("{}: not a case folder ({})", directory,
                                 ec ? ec.message() : "no such directory"));
  }
  const std::string file = (fs::path(directory) / "case.toml").string();
  if (!fs::exists(file, ec)) {
    throw InputError(fmt::format("{}: no case.toml in the case folder{}", file,
                                 ec ? " (" + ec.message() + ")" : ""));
  }
  return parse_case(io::read_file(file, std::size_t(1) << 20), file, directory);
}

namespace {
// sample.seeds = N (or a list) is an ensemble: the sweep sample.seed = [seed, ..., seed + N - 1]
// (or that list), so that each seed is a variant of its own and the report sees the ensemble.
void expand_seeds(toml::table& root, const std::string& file) {
  toml::table* sample = root["sample"].as_table();
  if (!sample || !sample->contains("seeds")) return;
  const toml::node& seeds = *sample->get("seeds");
  const std::string at = where(file, seeds.source()) + ": sample.seeds";
  if (const toml::node* seed = sample->get("seed"); seed && seed->is_array()) {
    throw InputError(fmt::format("{}: give the seeds once: as sample.seeds, or as a list in "
                                 "sample.seed ({}), not both",
                                 at, where(file, seed->source())));
  }
  toml::array list;
  if (const toml::array* given = seeds.as_array()) {
    if (given->size() < 2) {
      throw InputError(fmt::format("{}: an ensemble needs at least 2 seeds", at));
    }
    for (const auto& e : *given) {
      if (!e.is_integer() || e.value<std::int64_t>().value() < 0 ||
          e.value<std::int64_t>().value() > 4294967295LL) {
        throw InputError(fmt::format("{}: {}: a seed is an integer in [0, 4294967295]",
                                     where(file, e.source()), "sample.seeds"));
      }
      list.push_back(e.value<std::int64_t>().value());
    }
  } else if (const auto n = seeds.value<std::int64_t>(); seeds.is_integer() && n) {
    if (*n < 2 || *n > 1000) {
      throw InputError(fmt::format("{}: {} seeds; allowed: 2 to 1000 (or a list of seeds)", at, *n));
    }
    std::int64_t first = 1;
    if (const toml::node* seed = sample->get("seed")) {
      if (!seed->is_integer()) {
        throw InputError(fmt::format("{}: sample.seed: must be an integer", where(file, seed->source())));
      }
      first = seed->value<std::int64_t>().value();
    }
    if (first < 0 || first + *n - 1 > 4294967295LL) {
      throw InputError(fmt::format("{}: seeds {} to {} leave [0, 4294967295]", at, first,
                                   first + *n - 1));
    }
    for (std::int64_t k = 0; k < *n; ++k) list.push_back(first + k);
  } else {
    throw InputError(fmt::format("{}: give a number of seeds (2 to 1000) or a list of seeds", at));
  }
  sample->erase("seeds");
  sample->insert_or_assign("seed", std::move(list));
}
}  // namespace

std::vector<CaseSpec> parse_case(const std::string& source, const std::string& file,
                                 const std::string& directory) {
  check_nesting(source, file);
  std::stringstream text(source);
  toml::table root;
  try {
    root = toml::parse(text.str(), file);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}: {}", where(file, e.source()), e.description()));
  }
  check_known_keys(root, "", file);
  expand_seeds(root, file);
  const std::map<std::string, size_t> none;
  Reader discover(root, file, none);
  CaseSpec first = read_variant(discover, directory);
  std::vector<CaseSpec> out;
  if (discover.sweeps.empty()) {
    first.source_text = text.str();
    out.push_back(std::move(first));
    return out;
  }
  // The Cartesian product of the swept keys, the first key varying slowest.
  const auto& sweeps = discover.sweeps;
  for (const auto& [path, array] : sweeps) {
    if (path == "numerics.threads") {
      // Variants share the cores (claydem run gives each its part); a per-variant thread count
      // would be silently overruled.
      throw InputError(fmt::format(
          "{}: numerics.threads cannot be swept: it says how a run uses the machine, not what "
          "it computes, and the variants of a sweep share the cores; give one value, or use "
          "claydem run --threads",
          where(file, array->source())));
    }
    // Each value once: two variants of the same value would be one run done twice, into one
    // result folder.
    std::vector<std::string> seen;
    for (const auto& e : *array) {
      const std::string value = value_text(e);
      if (std::find(seen.begin(), seen.end(), value) != seen.end()) {
        throw InputError(fmt::format("{}: {}: the sweep lists {} twice; give each value once",
                                     where(file, e.source()), path, value));
      }
      seen.push_back(value);
    }
  }
  size_t total = 1;
  for (const auto& s : sweeps) total *= s.second->size();
  if (total > 1000)
    throw InputError(fmt::format("{}: the sweeps give {} variants (limit 1000)", file, total));
  for (size_t v = 0; v < total; ++v) {
    std::map<std::string, size_t> choice;
    size_t rest = v;
    for (size_t k = sweeps.size(); k-- > 0;) {
      choice[sweeps[k].first] = rest % sweeps[k].second->size();
      rest /= sweeps[k].second->size();
    }
    Reader r(root, file, choice);
    CaseSpec c = read_variant(r, directory);
    for (const auto& [path, array] : sweeps) {
      const std::string value = value_text((*array)[choice[path]]);
      const std::string leaf = path.substr(path.rfind('.') + 1);
      c.swept.emplace_back(path, value);
      c.variant += (c.variant.empty() ? "" : ",") + leaf + "=" + value;
    }
    c.source_text = text.str();
    out.push_back(std::move(c));
  }
  return out;
}

std::string key_reference_markdown() {
  std::string out;
  std::string section = "-";
  for (const auto& k : schema()) {
    const std::string p = k.path;
    const auto dot = p.find('.');
    const std::string sec = dot == std::string::npos ? "" : p.substr(0, dot);
    if (sec != section) {
      section = sec;
      out += fmt::format("\n### {}\n\n| key | default | allowed | meaning |\n|---|---|---|---|\n",
                         sec.empty() ? "top level" : "[" + sec + "]");
    }
    out +=
        fmt::format("| `{}` | {} | {} | {} |\n", dot == std::string::npos ? p : p.substr(dot + 1),
                    k.default_text, range_text(k), k.doc);
  }
  return out;
}

}  // namespace claydem::cases
