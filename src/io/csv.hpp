#pragma once
// A small RFC 4180 CSV reader (quoted fields may hold commas) that remembers line numbers, so
// errors can name the file, line and column.
#include <string>
#include <vector>

namespace claydem::io {

struct CsvTable {
  std::string path;
  std::vector<std::string> header;
  struct Row {
    int line = 0;
    std::vector<std::string> fields;
  };
  std::vector<Row> rows;

  // Index of a header column; throws InputError naming the file and the columns it has.
  int column(const std::string& name) const;
  bool has_column(const std::string& name) const;
  // The cell as a double; throws InputError "file:line: column 'x': ..." otherwise.
  double number(const Row& row, int column) const;
  const std::string& text(const Row& row, int column) const { return row.fields[column]; }
  [[noreturn]] void fail(const Row& row, int column, const std::string& message) const;
};

CsvTable read_csv(const std::string& path);
// Quotes a field when it holds a comma, quote or newline.
std::string csv_field(const std::string& text);

}  // namespace claydem::io
