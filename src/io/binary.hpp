#pragma once
// Raw binary values and arrays for checkpoints (same machine and build: no byte-order care).
#include <cstdint>
#include <istream>
#include <ostream>
#include <vector>

#include "pb/error.hpp"

namespace claydem::io {

template <class T>
void put(std::ostream& o, const T& v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void get(std::istream& in, T& v) {
  in.read(reinterpret_cast<char*>(&v), sizeof(T));
}
template <class T>
void put_vec(std::ostream& o, const std::vector<T>& v) {
  put(o, static_cast<std::uint64_t>(v.size()));
  o.write(reinterpret_cast<const char*>(v.data()),
          static_cast<std::streamsize>(v.size() * sizeof(T)));
}
// Throws InputError on an implausible length (a corrupt or foreign file).
template <class T>
void get_vec(std::istream& in, std::vector<T>& v) {
  std::uint64_t n = 0;
  get(in, n);
  if (n > (1ull << 32)) throw InputError("checkpoint: corrupt array length");
  v.resize(n);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}

}  // namespace claydem::io
