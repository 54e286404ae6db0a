#pragma once
// FNV-1a, 64 bits: a hash of bytes fixed by its definition (unlike std::hash, whose value may
// change with the standard library), for what is stored in files and compared later.
#include <cstdint>
#include <string_view>

namespace claydem::io {

constexpr std::uint64_t fnv1a_64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;  // the offset basis
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;  // the FNV prime
  }
  return h;
}

}  // namespace claydem::io
