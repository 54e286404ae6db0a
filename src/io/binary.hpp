#pragma once
// Raw binary values and arrays for checkpoints (same machine and build: no byte-order care).
#include <cstdint>
#include <initializer_list>
#include <istream>
#include <ostream>
#include <string_view>
#include <utility>
#include <vector>

#include "core/error.hpp"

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
// The version of a file by the magic it opens with: the version paired with the first of
// `magics` (16-byte strings, the 16th a NUL) whose first 15 characters open `bytes`; 0 if none.
inline int magic_version(std::string_view bytes,
                         std::initializer_list<std::pair<const char*, int>> magics) {
  for (const auto& [magic, version] : magics) {
    if (bytes.size() >= 15 && bytes.compare(0, 15, std::string_view(magic, 15)) == 0) {
      return version;
    }
  }
  return 0;
}

// The bytes left to read in a seekable stream.
inline std::uint64_t remaining_bytes(std::istream& in) {
  const auto here = in.tellg();
  if (here < 0) return 0;
  in.seekg(0, std::ios::end);
  const auto end = in.tellg();
  in.seekg(here);
  return end > here ? static_cast<std::uint64_t>(end - here) : 0;
}
// Throws InputError on a length longer than what is left of the file (a corrupt or foreign
// file), before allocating it.
template <class T>
void get_vec(std::istream& in, std::vector<T>& v) {
  std::uint64_t n = 0;
  get(in, n);
  if (!in || n > remaining_bytes(in) / sizeof(T)) {
    throw InputError("checkpoint: corrupt array length");
  }
  v.resize(n);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}

// Archives: one field list serves writing and reading alike, as in
//   template <class Archive> void serialize(Archive& ar, Thing& t) { ar.value(t.a); ... }
// A writer only reads the fields it is given; a reader fills them.
struct BinaryWriter {
  std::ostream& o;
  template <class T>
  void value(T& v) {
    put(o, v);
  }
  template <class T>
  void array(std::vector<T>& v) {
    put_vec(o, v);
  }
  // A vector of records, each through `each(record)`.
  template <class T, class Each>
  void sequence(std::vector<T>& v, Each&& each) {
    put(o, static_cast<std::uint64_t>(v.size()));
    for (auto& x : v) each(x);
  }
};
struct BinaryReader {
  std::istream& in;
  template <class T>
  void value(T& v) {
    get(in, v);
  }
  template <class T>
  void array(std::vector<T>& v) {
    get_vec(in, v);
  }
  template <class T, class Each>
  void sequence(std::vector<T>& v, Each&& each) {
    std::uint64_t n = 0;
    get(in, n);
    if (!in || n > remaining_bytes(in)) throw InputError("checkpoint: corrupt record count");
    v.resize(n);
    for (auto& x : v) {
      each(x);
      if (!in) break;
    }
  }
};

}  // namespace claydem::io
