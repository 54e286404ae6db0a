#include "pb/electrolyte.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <map>

#include "pb/constants.hpp"
#include "core/error.hpp"

namespace claydem::pb {
namespace {

struct SaltEntry {
  const char* name;
  const char* cation;
  int cation_valence;
  int cations_per_formula;
  const char* anion;
  int anion_valence;
  int anions_per_formula;
};

constexpr SaltEntry kSalts[] = {
    {"NaCl", "Na+", 1, 1, "Cl-", -1, 1},   {"KCl", "K+", 1, 1, "Cl-", -1, 1},
    {"LiCl", "Li+", 1, 1, "Cl-", -1, 1},   {"CaCl2", "Ca2+", 2, 1, "Cl-", -1, 2},
    {"MgCl2", "Mg2+", 2, 1, "Cl-", -1, 2}, {"Na2SO4", "Na+", 1, 2, "SO4^2-", -2, 1},
};

std::string trim(std::string_view s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

double parse_conc(std::string_view text, std::string_view context) {
  std::string t = trim(text);
  char* end = nullptr;
  double v = std::strtod(t.c_str(), &end);
  if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(v) || v <= 0.0) {
    throw InputError(
        fmt::format("electrolyte '{}': concentration '{}' is not a positive number "
                    "(mol/L)",
                    context, t));
  }
  return v;
}

// "Na+" -> +1, "Ca2+" or "Ca++" or "Ca^2+" -> +2, "SO4^2-" or "SO4--" -> -2.
Ion parse_ion_name(std::string_view raw) {
  std::string s = trim(raw);
  if (s.empty() || (s.back() != '+' && s.back() != '-')) {
    throw InputError(
        fmt::format("ion '{}' must end in its charge sign, e.g. Na+, Ca2+, Cl-, "
                    "SO4^2-",
                    s));
  }
  const char sign = s.back();
  size_t end = s.size();
  int repeats = 0;
  while (end > 0 && s[end - 1] == sign) {
    --end;
    ++repeats;
  }
  int magnitude = repeats;
  if (repeats == 1) {
    size_t digits_begin = end;
    while (digits_begin > 0 && std::isdigit(static_cast<unsigned char>(s[digits_begin - 1])))
      --digits_begin;
    if (digits_begin < end) {
      magnitude = std::atoi(s.substr(digits_begin, end - digits_begin).c_str());
      end = digits_begin;
    }
    if (end > 0 && s[end - 1] == '^') --end;
  }
  std::string base = s.substr(0, end);
  if (base.empty()) throw InputError(fmt::format("ion '{}' has no name before its charge", s));
  if (magnitude < 1 || magnitude > 4) {
    throw InputError(
        fmt::format("ion '{}': valence {} is outside 1..4 (write SO4^2- when the "
                    "formula ends in a digit)",
                    s, magnitude));
  }
  Ion ion;
  ion.valence = sign == '+' ? magnitude : -magnitude;
  ion.name = magnitude == 1 ? base + sign : fmt::format("{}{}{}", base, magnitude, sign);
  return ion;
}

void add_ion(std::vector<Ion>& ions, Ion ion) {
  for (auto& existing : ions) {
    if (existing.name == ion.name) {
      existing.conc_mol_per_l += ion.conc_mol_per_l;
      return;
    }
  }
  ions.push_back(std::move(ion));
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> parts;
  size_t start = 0;
  for (size_t i = 0; i <= s.size(); ++i) {
    if (i == s.size() || s[i] == sep) {
      parts.push_back(s.substr(start, i - start));
      start = i + 1;
    }
  }
  return parts;
}

}  // namespace

double Ion::number_density_per_m3() const {
  return 1000.0 * constants::avogadro_per_mol * conc_mol_per_l;
}

double Fluid::thermal_energy_j() const {
  return constants::boltzmann_j_per_k * temperature_k;
}

double Fluid::permittivity_f_per_m() const {
  return constants::vacuum_permittivity_f_per_m * eps_r;
}

double Fluid::ionic_strength_mol_per_l() const {
  double sum = 0.0;
  for (const auto& ion : ions) sum += ion.conc_mol_per_l * ion.valence * ion.valence;
  return 0.5 * sum;
}

double Fluid::charge_squared_density_per_m3() const {
  double sum = 0.0;
  for (const auto& ion : ions) sum += ion.number_density_per_m3() * ion.valence * ion.valence;
  return sum;
}

double Fluid::debye_kappa_per_m() const {
  const double e = constants::elementary_charge_c;
  return std::sqrt(e * e * charge_squared_density_per_m3() /
                   (permittivity_f_per_m() * thermal_energy_j()));
}

double Fluid::net_charge_mol_per_l() const {
  double sum = 0.0;
  for (const auto& ion : ions) sum += ion.conc_mol_per_l * ion.valence;
  return sum;
}

double Fluid::total_number_density_per_m3() const {
  double sum = 0.0;
  for (const auto& ion : ions) sum += ion.number_density_per_m3();
  return sum;
}

bool Fluid::is_symmetric() const {
  if (ions.empty()) return false;
  const int z = std::abs(ions.front().valence);
  double pos = 0.0, neg = 0.0;
  for (const auto& ion : ions) {
    if (std::abs(ion.valence) != z) return false;
    (ion.valence > 0 ? pos : neg) += ion.conc_mol_per_l;
  }
  return std::abs(pos - neg) <= 1e-12 * (pos + neg);
}

int Fluid::symmetric_valence() const {
  if (!is_symmetric()) {
    throw InputError(
        "this needs a symmetric z:z electrolyte (one cation and one anion valence, "
        "equal concentrations), e.g. NaCl or Mg2+/SO4^2-; the fluid given is not");
  }
  return std::abs(ions.front().valence);
}

void validate(const Fluid& fluid, std::string_view where) {
  const std::string at = where.empty() ? std::string() : std::string(where) + ": ";
  if (!(fluid.temperature_k >= 273.0 && fluid.temperature_k <= 373.0)) {
    throw InputError(fmt::format("{}temperature {} K is outside the supported range 273..373 K", at,
                                 fluid.temperature_k));
  }
  if (!(fluid.eps_r >= 2.0 && fluid.eps_r <= 100.0)) {
    throw InputError(
        fmt::format("{}relative permittivity {} is outside the supported range "
                    "2..100",
                    at, fluid.eps_r));
  }
  if (fluid.ions.empty()) throw InputError(at + "the fluid has no ions");
  bool has_pos = false, has_neg = false;
  double scale = 0.0;
  for (const auto& ion : fluid.ions) {
    if (!(ion.conc_mol_per_l > 0.0) || !std::isfinite(ion.conc_mol_per_l)) {
      throw InputError(fmt::format("{}ion {} has concentration {} mol/L; it must be positive", at,
                                   ion.name, ion.conc_mol_per_l));
    }
    has_pos |= ion.valence > 0;
    has_neg |= ion.valence < 0;
    scale += std::abs(ion.valence) * ion.conc_mol_per_l;
  }
  if (!has_pos || !has_neg) throw InputError(at + "the fluid needs both cations and anions");
  const double net = fluid.net_charge_mol_per_l();
  if (std::abs(net) > 1e-9 * scale) {
    throw InputError(
        fmt::format("{}the fluid is not electroneutral: sum z_i c_i = {:+.6g} mol/L "
                    "(cations {:.6g}, anions {:.6g} mol/L of charge)",
                    at, net, 0.5 * (scale + net), 0.5 * (scale - net)));
  }
  const double strength = fluid.ionic_strength_mol_per_l();
  if (strength < 0.999999e-6 || strength > 3.000001) {
    throw InputError(
        fmt::format("{}ionic strength {:.6g} mol/L is outside the supported range "
                    "1e-6..3 mol/L (1e-6..1 mol/L of any listed salt)",
                    at, strength));
  }
}

std::vector<std::string> known_salts() {
  std::vector<std::string> names;
  for (const auto& s : kSalts) names.emplace_back(s.name);
  return names;
}

std::vector<Ion> salt_ions(std::string_view salt, double conc_mol_per_l) {
  for (const auto& s : kSalts) {
    if (salt == s.name) {
      return {Ion{s.cation, s.cation_valence, s.cations_per_formula * conc_mol_per_l},
              Ion{s.anion, s.anion_valence, s.anions_per_formula * conc_mol_per_l}};
    }
  }
  std::string list;
  for (const auto& s : kSalts) list += (list.empty() ? "" : ", ") + std::string(s.name);
  throw InputError(
      fmt::format("unknown salt '{}'; known salts: {} (or give ions, e.g. "
                  "'Na+:1e-3,Cl-:1e-3')",
                  salt, list));
}

std::vector<Ion> parse_electrolyte(std::string_view spec_raw, double conc_for_single_salt) {
  const std::string spec = trim(spec_raw);
  if (spec.empty()) throw InputError("empty electrolyte specification");
  std::vector<Ion> ions;
  const bool has_colon = spec.find(':') != std::string::npos;
  const bool is_ion_list = has_colon && spec.find_first_of(",") != std::string::npos;
  if (!has_colon) {
    if (conc_for_single_salt == 0.0) {
      throw InputError(
          fmt::format("electrolyte '{}' names a salt without a concentration; give "
                      "one (mol/L) or write '{}:<conc>'",
                      spec, spec));
    }
    if (!(conc_for_single_salt > 0.0) || !std::isfinite(conc_for_single_salt)) {
      throw InputError(
          fmt::format("electrolyte '{}': concentration {} mol/L is not a positive "
                      "number",
                      spec, conc_for_single_salt));
    }
    for (auto& ion : salt_ions(spec, conc_for_single_salt)) add_ion(ions, std::move(ion));
    return ions;
  }
  // A single "X:c" is an ion when X ends in a sign, otherwise a salt.
  auto looks_like_ion = [](std::string_view name) {
    std::string t = trim(name);
    return !t.empty() && (t.back() == '+' || t.back() == '-');
  };
  const auto first_name = trim(spec.substr(0, spec.find(':')));
  if (is_ion_list || looks_like_ion(first_name)) {
    for (auto part : split(spec, ',')) {
      auto colon = part.find(':');
      if (colon == std::string_view::npos) {
        throw InputError(
            fmt::format("electrolyte '{}': ion entry '{}' must be NAME:CONC, e.g. "
                        "Ca2+:1e-3",
                        spec, trim(part)));
      }
      Ion ion = parse_ion_name(part.substr(0, colon));
      ion.conc_mol_per_l = parse_conc(part.substr(colon + 1), spec);
      add_ion(ions, std::move(ion));
    }
    return ions;
  }
  for (auto part : split(spec, '+')) {
    auto colon = part.find(':');
    if (colon == std::string_view::npos) {
      throw InputError(
          fmt::format("electrolyte '{}': mixture entry '{}' must be SALT:CONC, e.g. "
                      "NaCl:1e-3+CaCl2:1e-4",
                      spec, trim(part)));
    }
    const double c = parse_conc(part.substr(colon + 1), spec);
    for (auto& ion : salt_ions(trim(part.substr(0, colon)), c)) add_ion(ions, std::move(ion));
  }
  return ions;
}

}  // namespace claydem::pb
