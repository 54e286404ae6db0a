// The fluid: parsing, electroneutrality, Debye lengths against published values and against
// the CGS form of the literature.
#include <gtest/gtest.h>

#include <cmath>

#include "pb/electrolyte.hpp"
#include "core/error.hpp"
#include "pb/surface.hpp"

using namespace claydem;
using namespace claydem::pb;

namespace {
Fluid water(std::vector<Ion> ions, double eps_r = 80.0) {
  Fluid f;
  f.temperature_k = 298.15;
  f.eps_r = eps_r;
  f.ions = std::move(ions);
  return f;
}
}  // namespace

TEST(Electrolyte, NamedSaltsGiveStoichiometricIons) {
  const auto ions = parse_electrolyte("CaCl2", 1e-3);
  ASSERT_EQ(ions.size(), 2u);
  EXPECT_EQ(ions[0].name, "Ca2+");
  EXPECT_EQ(ions[0].valence, 2);
  EXPECT_DOUBLE_EQ(ions[1].conc_mol_per_l, 2e-3);
  const auto sulfate = parse_electrolyte("Na2SO4", 1e-3);
  EXPECT_EQ(sulfate[1].valence, -2);
  EXPECT_DOUBLE_EQ(sulfate[0].conc_mol_per_l, 2e-3);
}

TEST(Electrolyte, MixturesMergeCommonIons) {
  const auto ions = parse_electrolyte("NaCl:1e-3+CaCl2:1e-4", 0.0);
  ASSERT_EQ(ions.size(), 3u);
  EXPECT_DOUBLE_EQ(ions[1].conc_mol_per_l, 1.2e-3);  // Cl- from both salts
  validate(water(ions));
}

TEST(Electrolyte, ExplicitIonListsWithValences) {
  const auto ions = parse_electrolyte("Na+:1e-3, Ca2+:1e-4, Cl-:1.2e-3", 0.0);
  ASSERT_EQ(ions.size(), 3u);
  EXPECT_EQ(ions[1].valence, 2);
  EXPECT_EQ(parse_electrolyte("La3+:1e-4,Cl-:3e-4", 0)[0].valence, 3);
  EXPECT_EQ(parse_electrolyte("Mg++:1e-4,SO4--:1e-4", 0)[1].valence, -2);
  EXPECT_EQ(parse_electrolyte("Mg2+:1e-4,SO4^2-:1e-4", 0)[1].valence, -2);
}

TEST(Electrolyte, NonNeutralFluidReportsTheNetCharge) {
  try {
    validate(water(parse_electrolyte("Na+:1e-3,Cl-:2e-3", 0.0)));
    FAIL() << "expected an electroneutrality error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("-0.001 mol/L"), std::string::npos) << e.what();
  }
}

TEST(Electrolyte, BadSpecificationsAreRejected) {
  EXPECT_THROW(parse_electrolyte("NaBr", 1e-3), InputError);
  EXPECT_THROW(parse_electrolyte("NaCl", 0.0), InputError);
  EXPECT_THROW(parse_electrolyte("NaCl:abc", 0.0), InputError);
  EXPECT_THROW(parse_electrolyte("Na:1e-3,Cl-:1e-3", 0.0), InputError);
  EXPECT_THROW(parse_electrolyte("SO42-:1e-3,Na+:2e-3", 0.0), InputError);  // valence 42
}

// A negative concentration is not reported as a missing one.
TEST(Electrolyte, NegativeConcentrationOfASaltIsNamed) {
  for (double conc : {-1e-3, std::nan("")}) {
    try {
      parse_electrolyte("NaCl", conc);
      ADD_FAILURE() << "accepted " << conc;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("is not a positive number"), std::string::npos) << what;
      EXPECT_EQ(what.find("without a concentration"), std::string::npos) << what;
    }
  }
}

TEST(Electrolyte, DomainLimitsAreEnforced) {
  auto f = water(parse_electrolyte("NaCl", 1e-3));
  f.eps_r = 1.5;
  EXPECT_THROW(validate(f), InputError);
  f.eps_r = 80;
  f.temperature_k = 400;
  EXPECT_THROW(validate(f), InputError);
  EXPECT_THROW(validate(water(parse_electrolyte("NaCl", 1e-7))), InputError);
  EXPECT_THROW(validate(water(parse_electrolyte("NaCl", 5.0))), InputError);
}

// shared/physics.md: 30.7, 9.71, 3.07, 0.971 nm for a 1:1 salt at 298.15 K, eps_r 80; half of
// those for a 2:2 salt.
TEST(Electrolyte, DebyeLengthsMatchPublishedValues) {
  const double c[] = {1e-4, 1e-3, 1e-2, 1e-1};
  const double nm[] = {30.7, 9.71, 3.07, 0.971};
  for (int i = 0; i < 4; ++i) {
    const auto f = water(parse_electrolyte("NaCl", c[i]));
    EXPECT_NEAR(f.debye_length_m() * 1e9, nm[i], 0.0006 * nm[i]);
    const auto f22 = water(
        parse_electrolyte("Mg2+:" + std::to_string(c[i]) + ",SO4^2-:" + std::to_string(c[i]), 0.0));
    EXPECT_NEAR(f22.debye_length_m() * 1e9, nm[i] / 2, 0.0006 * nm[i]);
  }
}

// The literature's CGS/esu form: K^2 = 8 pi n v^2 e^2 / (eps k T), n per cm^3, e = 4.80320e-10
// esu, k in erg/K. Independent of the SI code path.
TEST(Electrolyte, DebyeParameterAgreesWithCgsForm) {
  const double e_esu = 4.803204712570263e-10;  // e / sqrt(4 pi eps0) in cgs
  const double k_erg = 1.380649e-16;
  for (double c : {1e-5, 1e-3, 0.3}) {
    for (int v : {1, 2}) {
      const std::string s =
          v == 1 ? "NaCl" : "Mg2+:" + std::to_string(c) + ",SO4^2-:" + std::to_string(c);
      auto f = water(parse_electrolyte(s, c), 78.54);
      const double n_per_cm3 = f.ions[0].conc_mol_per_l * 6.02214076e23 / 1000.0;
      const double k_cgs = std::sqrt(8.0 * M_PI * n_per_cm3 * v * v * e_esu * e_esu /
                                     (78.54 * k_erg * 298.15));  // 1/cm
      EXPECT_NEAR(f.debye_kappa_per_m() / (k_cgs * 100.0), 1.0, 1e-9);
    }
  }
}

TEST(Surface, ChargeFromCecAndSpecificSurface) {
  // 1 meq/g over 800 m^2/g is 0.1206 C/m^2 (shared/physics.md), negative.
  EXPECT_NEAR(Surface::from_cec(1.0, 800.0).charge_c_per_m2, -0.12060, 1e-5);
  EXPECT_THROW(validate(Surface::charge(-0.6)), InputError);
  EXPECT_THROW(validate(Surface::potential(1.5)), InputError);
}
