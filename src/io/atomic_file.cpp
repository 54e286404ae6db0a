#include "io/atomic_file.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>

#include "pb/error.hpp"

namespace claydem::io {

AtomicFile::AtomicFile(std::string path)
    : path_(std::move(path)), temp_(fmt::format("{}.tmp.{}", path_, ::getpid())) {
  out_.open(temp_, std::ios::out | std::ios::trunc);
  if (!out_) throw InputError(fmt::format("{}: cannot open for writing", path_));
  out_.precision(17);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::remove(temp_.c_str());
  }
}

void AtomicFile::commit() {
  out_.flush();
  if (!out_) throw InputError(fmt::format("{}: write failed", path_));
  out_.close();
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    throw InputError(fmt::format("{}: cannot rename the finished file into place", path_));
  }
  committed_ = true;
}

}  // namespace claydem::io
