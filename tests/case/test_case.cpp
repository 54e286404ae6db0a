// The case library's own arithmetic against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "case/ensemble.hpp"
#include "case/model.hpp"
#include "case/spec.hpp"
#include "core/error.hpp"
#include "io/hash.hpp"

using claydem::cases::compression_index;

// On an exact line e = a - Cc log10(sigma) the least-squares slope is Cc, stages outside
// 100-1000 kPa (by target) do not count, and the unloading branch is ignored.
TEST(CompressionIndex, ExactOnALineOverTheLoadingBranch) {
  std::vector<double> target = {5e4, 1e5, 2e5, 4e5, 8e5, 1.6e6, 4e5};
  std::vector<double> sigma = target, e;
  sigma[1] = 0.9998e5;  // a stage ending just below its target still belongs to it
  for (double s : sigma) e.push_back(7.0 - 2.5 * std::log10(s));
  e.back() = 100.0;  // unloading: must not enter
  e.front() = -50.0;  // below the range: must not enter
  EXPECT_NEAR(compression_index(target, sigma, e), 2.5, 1e-12);
}

TEST(CompressionIndex, NeedsTwoStagesInTheRange) {
  EXPECT_TRUE(std::isnan(compression_index({1e5}, {1e5}, {3.0})));
  EXPECT_TRUE(std::isnan(compression_index({2e6, 4e6}, {2e6, 4e6}, {3.0, 2.0})));
}

// Stages are chosen by their target: one that ended at 99.98 kPa is the 100 kPa stage (chosen
// by measured stress it would drop out, leaving one stage and no Cc).
TEST(CompressionIndex, ChoosesStagesByTarget) {
  const double cc = compression_index({1e5, 2e5}, {0.9998e5, 2e5}, {10.0, 9.0});
  EXPECT_NEAR(cc, 1.0 / (std::log10(2e5) - std::log10(0.9998e5)), 1e-12);
}

// The hash a progress file keeps of its case.toml: FNV-1a 64 against the published test
// vectors of its authors (so it cannot drift with a library, as std::hash may).
TEST(CaseHash, Fnv1a64MatchesThePublishedVectors) {
  EXPECT_EQ(claydem::io::fnv1a_64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(claydem::io::fnv1a_64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(claydem::io::fnv1a_64("foobar"), 0x85944171f73967e8ull);
}

// ---- the case schema: one source for each setting ---------------------------------------------
namespace {
using claydem::cases::CaseSpec;

CaseSpec read_case(const std::string& extra) {
  const std::string text = "[loading]\nfirst_kpa = 10\nlast_kpa = 40\n" + extra;
  return claydem::cases::parse_case(text, "test.toml", CLAYDEM_SOURCE_DIR).front();
}

// The default column of `claydem validate --keys` (docs/cases.md), by key path.
std::map<std::string, std::string> table_defaults() {
  std::map<std::string, std::string> out;
  std::istringstream in(claydem::cases::key_reference_markdown());
  std::string section;  // "clay." under "### [clay]"
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("### [", 0) == 0) section = line.substr(5, line.find(']') - 5) + ".";
    if (line.rfind("| `", 0) != 0) continue;
    const size_t k0 = 3, k1 = line.find('`', k0);
    const size_t d0 = line.find("| ", k1) + 2, d1 = line.find(" |", d0);
    out[section + line.substr(k0, k1 - k0)] = line.substr(d0, d1 - d0);
  }
  return out;
}
}  // namespace

// A case that gives no value for a key gets the default the key table prints (the reader takes
// it from the schema, so no second copy can drift from the documented one).
TEST(Schema, UnsetKeysGetTheDocumentedDefaults) {
  const CaseSpec c = read_case("");
  const auto table = table_defaults();
  const std::map<std::string, double> read = {
      {"clay.specific_surface_m2_per_g", c.clay.specific_surface_m2_per_g},
      {"clay.cec_meq_per_g", c.clay.cec_meq_per_g},
      {"clay.solid_density_kg_per_m3", c.clay.solid_density_kg_per_m3},
      {"fluid.concentration_mol_per_l", c.fluid.concentration_mol_per_l},
      {"fluid.eps_r", c.fluid.eps_r},
      {"fluid.temperature_k", c.fluid.temperature_k},
      {"double_layer.panels", c.double_layer.panels},
      {"double_layer.cutoff_pressure_fraction", c.double_layer.cutoff_pressure_fraction},
      {"contact.normal_stiffness_pa", c.contact.normal_stiffness_pa},
      {"contact.stiffness_to_stress", c.contact.stiffness_to_stress},
      {"contact.tangential_to_normal", c.contact.tangential_to_normal},
      {"contact.friction", c.contact.friction},
      {"contact.damping_ratio", c.contact.damping_ratio},
      {"sample.platelets", c.sample.platelets},
      {"sample.seed", c.sample.seed},
      {"sample.stack_columns", 3.0},  // read only for a stack: checked below
      {"loading.factor", c.stages_pa[1] / c.stages_pa[0]},
      {"numerics.time_step_factor", c.numerics.time_step_factor},
      {"numerics.damping_coefficient", c.numerics.damping_coefficient},
      {"numerics.double_layer_max_interval", c.numerics.double_layer_max_interval},
      {"numerics.inertial_number", c.numerics.stage.inertial_number},
      {"numerics.servo_band", c.numerics.stage.servo_band},
      {"numerics.servo_tolerance", c.numerics.stage.servo_tolerance},
      {"numerics.max_unbalanced_force_ratio", c.numerics.stage.max_unbalanced_force_ratio},
      {"numerics.max_kinetic_energy_ratio", c.numerics.stage.max_kinetic_energy_ratio},
      {"numerics.max_void_ratio_drift", c.numerics.stage.max_void_ratio_drift},
      {"numerics.drift_window", static_cast<double>(c.numerics.stage.drift_window)},
      {"numerics.max_steps_per_stage", static_cast<double>(c.numerics.stage.max_steps)},
      {"numerics.min_steps_per_stage", static_cast<double>(c.numerics.stage.min_steps)},
      {"numerics.check_every", static_cast<double>(c.numerics.stage.check_every)},
      {"numerics.checkpoint_every_s", c.numerics.checkpoint_every_s},
  };
  for (const auto& [key, value] : read) {
    ASSERT_TRUE(table.count(key)) << key;
    EXPECT_EQ(value, std::stod(table.at(key))) << key;
  }
  const CaseSpec stack = read_case(
      "[clay]\nlength_distribution = \"fixed\"\nlength_nm = 2000\n[sample]\ngeneration = "
      "\"stack\"\n");
  EXPECT_EQ(stack.sample.stack_columns, std::stod(table.at("sample.stack_columns")));
  const CaseSpec dynamics = read_case("[numerics]\nsolver = \"dynamics\"\n");
  EXPECT_EQ(dynamics.numerics.mass_scale, std::stod(table.at("numerics.mass_scale")));
  // The choices' defaults, by name.
  using claydem::cases::name;
  EXPECT_EQ(table.at("clay.consistency"), "check");
  EXPECT_EQ(table.at("clay.length_distribution"), name(c.clay.length_distribution));
  EXPECT_EQ(table.at("double_layer.law"), name(c.double_layer.law));
  EXPECT_EQ(table.at("double_layer.quadrature"), name(c.double_layer.quadrature));
  EXPECT_EQ(table.at("sample.generation"), name(c.sample.generation));
  EXPECT_EQ(table.at("sample.orientation"), name(c.sample.orientation));
  EXPECT_EQ(table.at("numerics.solver"), name(c.numerics.solver));
  EXPECT_EQ(table.at("numerics.fire_masses"), name(c.numerics.fire_masses));
  EXPECT_EQ(table.at("numerics.damping"), name(dynamics.numerics.damping));
  EXPECT_EQ(table.at("output.snapshots"), name(c.output.snapshots));
  EXPECT_EQ(table.at("output.pictures"), name(c.output.pictures));
  EXPECT_EQ(table.at("output.plots"), c.output.plots ? "true" : "false");
  EXPECT_EQ(table.at("fluid.electrolyte"), c.fluid.electrolyte);
}

// Every name a choice key allows reads as the enum value of that name, and no other name is
// allowed (the error lists the names).
TEST(Schema, EveryChoiceReadsAsItsEnum) {
  using namespace claydem::cases;
  for (const auto& ch : Choices<Law>::list) {
    const std::string extra = std::string("[double_layer]\nlaw = \"") + ch.name + "\"\n" +
                              (ch.value == Law::fit ? "fit = \"u = 0.1\"\n" : "");
    EXPECT_EQ(read_case(extra).double_layer.law, ch.value) << ch.name;
  }
  for (const auto& ch : Choices<LengthShape>::list) {
    const std::map<LengthShape, std::string> params = {
        {LengthShape::fixed, "length_nm = 20\n"},
        {LengthShape::uniform, ""},
        {LengthShape::normal, "length_mean_nm = 20\nlength_sd_nm = 2\n"},
        {LengthShape::lognormal, "length_median_nm = 20\nlength_log_sd = 0.5\n"}};
    const CaseSpec c = read_case(std::string("[clay]\nlength_distribution = \"") + ch.name +
                                 "\"\n" + params.at(ch.value));
    EXPECT_EQ(c.clay.length_distribution, ch.value) << ch.name;
  }
  for (const auto& ch : Choices<claydem::dem::Damping>::list) {
    const CaseSpec c = read_case(std::string("[numerics]\nsolver = \"dynamics\"\ndamping = \"") +
                                 ch.name + "\"\n");
    EXPECT_EQ(c.numerics.damping, ch.value) << ch.name;
  }
  for (const auto& ch : Choices<claydem::dem::FireMasses>::list) {
    const CaseSpec c = read_case(std::string("[numerics]\nfire_masses = \"") + ch.name + "\"\n");
    EXPECT_EQ(c.numerics.fire_masses, ch.value) << ch.name;
  }
  for (const auto& ch : Choices<Pictures>::list) {
    EXPECT_EQ(read_case(std::string("[output]\npictures = \"") + ch.name + "\"\n").output.pictures,
              ch.value)
        << ch.name;
  }
  try {
    read_case("[numerics]\nsolver = \"verlet\"\n");
    FAIL() << "an unknown solver was read";
  } catch (const claydem::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("one of fire, dynamics"), std::string::npos) << e.what();
  }
  // FIRE's masses with the other solver would do nothing: an error naming the key.
  try {
    read_case("[numerics]\nsolver = \"dynamics\"\nfire_masses = \"true\"\n");
    FAIL() << "fire_masses was read under dynamics";
  } catch (const claydem::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("numerics.fire_masses"), std::string::npos) << what;
    EXPECT_NE(what.find("a fire setting"), std::string::npos) << what;
  }
}

// ---- ensembles --------------------------------------------------------------------------------
// Student's t at 97.5 % against the printed tables (Abramowitz and Stegun, table 26.10), and
// the summary of a hand-computed sample: 1, 2, 3, 4 has mean 2.5, SD sqrt(5/3) = 1.29099, SE
// 0.645497 and, with t(3) = 3.18245, the interval 2.5 -+ 2.05426.
TEST(Ensemble, StudentQuantileAndSummary) {
  using claydem::cases::student_t975;
  EXPECT_NEAR(student_t975(1), 12.7062, 1e-4);
  EXPECT_NEAR(student_t975(3), 3.18245, 1e-5);
  EXPECT_NEAR(student_t975(15), 2.13145, 1e-5);
  EXPECT_NEAR(student_t975(120), 1.97993, 1e-5);
  const auto s = claydem::cases::summarize({1.0, 2.0, NAN, 3.0, 4.0});  // NaN: not a sample
  EXPECT_EQ(s.n, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_NEAR(s.sd, std::sqrt(5.0 / 3.0), 1e-14);
  EXPECT_NEAR(s.se, std::sqrt(5.0 / 3.0) / 2.0, 1e-14);
  EXPECT_NEAR(s.hi - s.mean, 2.05426, 1e-5);
  EXPECT_NEAR(s.mean - s.lo, 2.05426, 1e-5);
  const auto one = claydem::cases::summarize({7.0});
  EXPECT_EQ(one.n, 1);
  EXPECT_EQ(one.mean, 7.0);
  EXPECT_TRUE(std::isnan(one.sd) && std::isnan(one.lo));
}

// sample.seeds = N is the sweep of sample.seed from its value on; a list is taken as given;
// with a seed list beside it, or fewer than two seeds, it is an error naming the key.
TEST(Ensemble, SeedsExpandIntoASeedSweep) {
  const std::string base = "[loading]\nfirst_kpa = 10\nlast_kpa = 40\n[sample]\n";
  auto seeds_of = [&](const std::string& extra) {
    std::vector<unsigned> out;
    for (const auto& v : claydem::cases::parse_case(base + extra, "test.toml", CLAYDEM_SOURCE_DIR)) {
      out.push_back(v.sample.seed);
      EXPECT_EQ(v.swept.front().first, "sample.seed");
    }
    return out;
  };
  EXPECT_EQ(seeds_of("seeds = 3\n"), (std::vector<unsigned>{1, 2, 3}));
  EXPECT_EQ(seeds_of("seed = 10\nseeds = 2\n"), (std::vector<unsigned>{10, 11}));
  EXPECT_EQ(seeds_of("seeds = [4, 9, 2]\n"), (std::vector<unsigned>{4, 9, 2}));
  for (const char* bad : {"seed = [1, 2]\nseeds = 2\n", "seeds = 1\n", "seeds = [5]\n",
                          "seeds = 2.5\n", "seeds = [1, -2]\n", "seeds = 1001\n"}) {
    try {
      claydem::cases::parse_case(base + bad, "test.toml", CLAYDEM_SOURCE_DIR);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const claydem::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("sample.seeds"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("test.toml:"), std::string::npos) << e.what();
    }
  }
}
