// A seeded mutation driver for the readers of user input (docs/validation.md, "Reliability"):
// the case reader and the CSV readers, on thousands of mutations of the shipped quickstart case
// and of a sample file. Every input must give a case (or table) or an InputError, the error
// that the command line turns into exit 2 with the file named. Anything else (another
// exception, a crash under the sanitizers, a hang past ctest's timeout) fails, with the input.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "case/model.hpp"
#include "case/spec.hpp"
#include "dem/generation.hpp"
#include "io/csv.hpp"
#include "core/error.hpp"

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// One mutation of text: a flipped bit, a token put in, a range cut out or doubled, a line
// swapped, a number made extreme. Several of them at a time.
std::string mutate(const std::string& base, std::mt19937_64& rng) {
  static const std::vector<std::string> tokens = {
      "[", "]", "[[", "]]", "{", "}", "=", "\"", "'", ".", ",", "#", "\n", "-", "+", "e",
      "1e308", "-1e308", "1e-320", "0", "-0", "nan", "inf", "-inf", "true", "1.0000001",
      "4294967296", "9223372036854775808", "\"\"\"", "\\u0000", "a.b.c", "[x]", "[[x]]"};
  std::string t = base;
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits && !t.empty(); ++e) {
    const size_t at = rng() % t.size();
    switch (rng() % 6) {
      case 0:
        t[at] = static_cast<char>(t[at] ^ (1 << (rng() % 8)));
        break;
      case 1:
        t.insert(at, tokens[rng() % tokens.size()]);
        break;
      case 2:
        t.erase(at, 1 + rng() % 16);
        break;
      case 3:
        t.insert(at, t.substr(at, 1 + rng() % 64));
        break;
      case 4: {  // a whole line moved elsewhere
        const size_t a = t.rfind('\n', at), b = t.find('\n', at);
        if (a != std::string::npos && b != std::string::npos && b > a) {
          const std::string line = t.substr(a, b - a);
          t.erase(a, b - a);
          t.insert(rng() % (t.size() + 1), line);
        }
        break;
      }
      default: {  // the next number made extreme
        const size_t d = t.find_first_of("0123456789", at);
        if (d != std::string::npos) {
          const size_t end = t.find_first_not_of("0123456789.e-+", d);
          t.replace(d, end - d, tokens[16 + rng() % 11]);
        }
      }
    }
  }
  return t;
}

struct FuzzCount {
  int read = 0, refused = 0;
};

// Feeds `inputs` mutations of base to read(text): each must return or throw InputError; any
// other exception fails the test with the input, and ends the pass.
template <class Read>
FuzzCount drive(const std::string& base, std::uint64_t seed, int inputs, Read&& read) {
  std::mt19937_64 rng(seed);
  FuzzCount count;
  for (int k = 0; k < inputs; ++k) {
    const std::string text = mutate(base, rng);
    try {
      read(text);
      ++count.read;
    } catch (const claydem::InputError&) {
      ++count.refused;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "input " << k << " threw " << e.what() << " instead of an InputError:\n"
                    << text;
      break;
    }
  }
  return count;
}

}  // namespace

// 20000 mutations of the quickstart's case.toml through the reader; every 400th that reads as
// a case is also built into its model (the pressure tables: slow, so a sample).
TEST(Fuzz, TheCaseReaderGivesACaseOrAClearError) {
  const std::string base = read_text(std::string(CLAYDEM_SOURCE_DIR) + "/cases/quickstart/case.toml");
  ASSERT_FALSE(base.empty());
  const std::string dir = ::testing::TempDir();
  int accepted = 0, built = 0;
  const FuzzCount c = drive(base, 20261218, 20000, [&](const std::string& text) {
    const auto variants = claydem::cases::parse_case(text, dir + "/case.toml", dir);
    if (accepted++ % 400 == 0) {
      for (const auto& v : variants) claydem::cases::build_model(v);
      ++built;
    }
  });
  const int read = c.read, refused = c.refused;
  RecordProperty("read", read);
  RecordProperty("refused", refused);
  std::printf("case reader: 20000 inputs, %d read, %d clear errors, %d models built\n", read,
              refused, built);
  EXPECT_EQ(read + refused, 20000);
  EXPECT_GT(read, 1000);  // the mutations are not all fatal: the reader's checks are exercised
  EXPECT_GT(refused, 1000);
}

// 4000 mutations of a sample file through the CSV reader and the sample's reader.
TEST(Fuzz, TheSampleReaderGivesASampleOrAClearError) {
  const std::string base =
      "x_m,y_m,angle_rad,length_m\n1e-6,2e-7,0,2e-6\n3e-6,6e-7,0.1,2e-6\n"
      "\"5e-6\",1e-6,-0.2,1.5e-6\n# a comment\n2e-6,3e-6,1.5,1e-6\n";
  const std::string path = ::testing::TempDir() + "/fuzz_sample.csv";
  const claydem::dem::PeriodicCell cell{1e-5, 1e-5};
  const FuzzCount c = drive(base, 18122026, 4000, [&](const std::string& text) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
    claydem::dem::read_configuration_csv(path, cell, 1e-9);
  });
  const int read = c.read, refused = c.refused;
  std::filesystem::remove(path);
  std::printf("sample reader: 4000 inputs, %d read, %d clear errors\n", read, refused);
  EXPECT_EQ(read + refused, 4000);
  EXPECT_GT(read, 100);
  EXPECT_GT(refused, 100);
}
