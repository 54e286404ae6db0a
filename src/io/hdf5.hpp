#pragma once
// Thin HDF5 helpers shared by the snapshot writer and the case results (HDF5 C API).
#include <cstdint>
#include <string>
#include <vector>

namespace claydem::io::h5 {

using Id = std::int64_t;  // hid_t

Id create_file(const std::string& path);  // truncates; InputError when it cannot
void close_file(Id file);
Id create_group(Id parent, const std::string& name);
void close_group(Id group);
// A rows x cols dataset (cols == 1: one-dimensional).
void write(Id group, const std::string& name, const double* data, std::size_t rows,
           std::size_t cols = 1);
void write(Id group, const std::string& name, const int* data, std::size_t rows,
           std::size_t cols = 1);
inline void write(Id group, const std::string& name, const std::vector<double>& v) {
  write(group, name, v.data(), v.size());
}
void attribute(Id object, const std::string& name, double value);
void attribute(Id object, const std::string& name, const std::string& value);
void flush(Id file);

}  // namespace claydem::io::h5
