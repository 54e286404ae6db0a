#pragma once
// The pore fluid: temperature, permittivity and a list of ions (docs/theory.md, section 2).
#include <string>
#include <string_view>
#include <vector>

namespace claydem::pb {

struct Ion {
  std::string name;  // e.g. "Na+", "Ca2+", "SO4 2-"
  int valence = 0;   // signed
  double conc_mol_per_l = 0.0;
  double number_density_per_m3() const;
};

struct Fluid {
  double temperature_k = 298.15;
  double eps_r = 78.54;
  std::vector<Ion> ions;

  double thermal_energy_j() const;
  double permittivity_f_per_m() const;
  // Ionic strength 1/2 sum c_i z_i^2 in mol/L.
  double ionic_strength_mol_per_l() const;
  // sum_i n_i z_i^2, 1/m^3: sets the Debye parameter and the reduced PB variables.
  double charge_squared_density_per_m3() const;
  // K^2 = e^2 sum n_i z_i^2 / (eps0 eps_r k_B T), the Debye parameter of the whole mixture.
  double debye_kappa_per_m() const;
  double debye_length_m() const { return 1.0 / debye_kappa_per_m(); }
  // sum_i z_i c_i in mol/L (zero for a neutral fluid).
  double net_charge_mol_per_l() const;
  // True when all ions share |z| with opposite signs and equal normality: a symmetric z:z fluid.
  bool is_symmetric() const;
  int symmetric_valence() const;  // |z| of a symmetric fluid; throws otherwise
  // Total bulk number density of ions, 1/m^3 (for the van 't Hoff pressure).
  double total_number_density_per_m3() const;
};

// Checks the physical domain claydem is verified on (docs/pb.md, "Domain") and electroneutrality.
// Throws InputError naming the offending quantity; `where` prefixes the message.
void validate(const Fluid& fluid, std::string_view where = {});

// Parses an electrolyte specification:
//   "NaCl"                       a named salt, with conc_mol_per_l given separately;
//   "NaCl:1e-3+CaCl2:1e-4"       a mixture of named salts with their concentrations;
//   "Na+:1e-3,Ca2+:1e-4,Cl-:1.2e-3"  an explicit ion list with signed valences.
// Ions of the same name are merged. Throws InputError on anything else.
std::vector<Ion> parse_electrolyte(std::string_view spec, double conc_mol_per_l_for_single_salt);

// Named salts known to claydem: NaCl, KCl, LiCl, CaCl2, MgCl2, Na2SO4.
std::vector<std::string> known_salts();
std::vector<Ion> salt_ions(std::string_view salt, double conc_mol_per_l);

}  // namespace claydem::pb
