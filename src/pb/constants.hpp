#pragma once
// CODATA 2018 exact SI values (docs/theory.md, section 1).
namespace claydem::constants {
inline constexpr double elementary_charge_c = 1.602176634e-19;
inline constexpr double boltzmann_j_per_k = 1.380649e-23;
inline constexpr double avogadro_per_mol = 6.02214076e23;
inline constexpr double vacuum_permittivity_f_per_m = 8.8541878128e-12;
inline constexpr double faraday_c_per_mol = elementary_charge_c * avogadro_per_mol;
inline constexpr double pi = 3.14159265358979323846;
}  // namespace claydem::constants
