#include "io/csv.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "io/atomic_file.hpp"
#include "core/error.hpp"

namespace claydem::io {
namespace {

std::vector<std::string> split_record(const std::string& line, const std::string& path,
                                      int number) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(field);
      field.clear();
    } else if (c != '\r') {
      field += c;
    }
  }
  if (quoted) throw InputError(fmt::format("{}:{}: unterminated quoted field", path, number));
  fields.push_back(field);
  for (auto& f : fields) {
    const auto a = f.find_first_not_of(" \t");
    const auto b = f.find_last_not_of(" \t");
    f = a == std::string::npos ? std::string() : f.substr(a, b - a + 1);
  }
  return fields;
}

}  // namespace

int CsvTable::column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  std::string have;
  for (const auto& h : header) have += (have.empty() ? "" : ", ") + h;
  throw InputError(fmt::format("{}: missing column '{}' (the header has: {})", path, name, have));
}

bool CsvTable::has_column(const std::string& name) const {
  for (const auto& h : header)
    if (h == name) return true;
  return false;
}

void CsvTable::fail(const Row& row, int col, const std::string& message) const {
  throw InputError(fmt::format("{}:{}: column '{}': {}", path, row.line, header[col], message));
}

namespace {
std::string quoted_excerpt(const std::string& text) {
  // Printable, and at most 40 characters of it: a 5 MB field is not echoed whole.
  std::string out;
  for (size_t i = 0; i < text.size() && out.size() < 40; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    out += c >= 0x20 && c < 0x7f ? static_cast<char>(c) : '?';
  }
  return text.size() > 40 ? fmt::format("'{}...' ({} bytes)", out, text.size())
                          : "'" + out + "'";
}
}  // namespace

double CsvTable::number(const Row& row, int col) const {
  const std::string& t = row.fields[col];
  // A decimal number: digits, sign, point and exponent only (strtod would also take hex,
  // and stop silently at an embedded NUL byte).
  const bool decimal =
      !t.empty() && t.find_first_not_of("0123456789+-.eE") == std::string::npos;
  char* end = nullptr;
  const double v = decimal ? std::strtod(t.c_str(), &end) : 0.0;
  if (!decimal || end != t.c_str() + t.size() || !std::isfinite(v)) {
    fail(row, col, fmt::format("{} is not a number", quoted_excerpt(t)));
  }
  return v;
}

CsvTable read_csv(const std::string& path) {
  // A regular file of bounded size (not /dev/zero, a FIFO or a folder), read whole.
  constexpr std::size_t kMaxBytes = std::size_t(256) << 20, kMaxLine = std::size_t(1) << 20;
  std::istringstream in(read_file(path, kMaxBytes));
  CsvTable t;
  t.path = path;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.size() > kMaxLine) {
      throw InputError(fmt::format("{}:{}: a line of {} bytes; at most {} are allowed", path,
                                   number, line.size(), kMaxLine));
    }
    // A UTF-8 byte-order mark (spreadsheets write one) is not part of the first column's name.
    if (number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (line[line.find_first_not_of(" \t")] == '#') continue;
    auto fields = split_record(line, path, number);
    if (t.header.empty()) {
      for (size_t i = 0; i < fields.size(); ++i) {
        for (size_t j = 0; j < i; ++j) {
          if (fields[i] == fields[j]) {
            throw InputError(
                fmt::format("{}:{}: the header names column '{}' twice", path, number, fields[i]));
          }
        }
      }
      t.header = std::move(fields);
      continue;
    }
    if (fields.size() != t.header.size()) {
      throw InputError(
          fmt::format("{}:{}: {} fields, but the header has {} (quote fields that "
                      "hold commas)",
                      path, number, fields.size(), t.header.size()));
    }
    t.rows.push_back({number, std::move(fields)});
  }
  if (t.header.empty())
    throw InputError(fmt::format("{}: empty file, expected a header line", path));
  return t;
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

}  // namespace claydem::io
