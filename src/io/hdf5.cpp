#include "io/hdf5.hpp"

#include <fmt/format.h>
#include <hdf5.h>

#include "core/error.hpp"

namespace claydem::io::h5 {

Id create_file(const std::string& path) {
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0) throw InputError(fmt::format("{}: cannot create the HDF5 file", path));
  return f;
}

void close_file(Id file) { H5Fclose(file); }

Id create_group(Id parent, const std::string& name) {
  const hid_t g = H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0) throw InputError(fmt::format("HDF5: cannot create group {}", name));
  return g;
}

void close_group(Id group) { H5Gclose(group); }

namespace {
void write_any(Id group, const std::string& name, const void* data, hid_t type, std::size_t rows,
               std::size_t cols) {
  hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr);
  const hid_t set =
      H5Dcreate2(group, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (set < 0) throw InputError(fmt::format("HDF5: cannot create dataset {}", name));
  if (rows > 0) H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
  H5Dclose(set);
  H5Sclose(space);
}
}  // namespace

void write(Id group, const std::string& name, const double* data, std::size_t rows,
           std::size_t cols) {
  write_any(group, name, data, H5T_NATIVE_DOUBLE, rows, cols);
}

void write(Id group, const std::string& name, const int* data, std::size_t rows,
           std::size_t cols) {
  write_any(group, name, data, H5T_NATIVE_INT, rows, cols);
}

void attribute(Id object, const std::string& name, double value) {
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attr =
      H5Acreate2(object, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(attr, H5T_NATIVE_DOUBLE, &value);
  H5Aclose(attr);
  H5Sclose(space);
}

void attribute(Id object, const std::string& name, const std::string& value) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, std::max<std::size_t>(1, value.size()));
  H5Tset_strpad(type, H5T_STR_NULLPAD);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attr = H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(attr, type, value.empty() ? " " : value.data());
  H5Aclose(attr);
  H5Sclose(space);
  H5Tclose(type);
}

void flush(Id file) { H5Fflush(file, H5F_SCOPE_GLOBAL); }

}  // namespace claydem::io::h5
