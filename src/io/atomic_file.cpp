#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/error.hpp"

namespace claydem::io {

namespace {
std::string why() { return std::strerror(errno); }

// fsync of a file by name (after the stream that wrote it is closed).
bool sync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}
}  // namespace

void fault_point() {
  static const long kill_at = [] {
    const char* v = std::getenv("CLAYDEM_FAULT_KILL_AT");
    return v ? std::atol(v) : 0L;
  }();
  static std::atomic<long> calls{0};
  if (kill_at > 0 && ++calls == kill_at) ::kill(::getpid(), SIGKILL);
}

void sync_parent_folder(const std::string& path) {
  const std::string parent = std::filesystem::path(path).parent_path().string();
  const std::string dir = parent.empty() ? std::string(".") : parent;
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // best effort: the rename itself has happened
  ::fsync(fd);
  ::close(fd);
}

AtomicFile::AtomicFile(std::string path)
    : path_(std::move(path)), temp_(fmt::format("{}.tmp.{}", path_, ::getpid())) {
  out_.open(temp_, std::ios::out | std::ios::trunc);
  if (!out_) throw InputError(fmt::format("{}: cannot open for writing ({})", temp_, why()));
  out_.precision(17);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::remove(temp_.c_str());
  }
}

void AtomicFile::commit() {
  errno = 0;
  out_.flush();
  if (!out_) {
    const std::string reason = errno ? why() : "write failed";
    throw InputError(fmt::format("{}: cannot write ({})", path_, reason));
  }
  out_.close();
  if (!out_ || !sync_file(temp_)) {
    throw InputError(fmt::format("{}: cannot write ({})", path_, errno ? why() : "close failed"));
  }
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    throw InputError(fmt::format("{}: cannot rename the finished file into place ({})", path_,
                                 why()));
  }
  committed_ = true;
  sync_parent_folder(path_);
}

void write_file_atomic(const std::string& path, std::string_view bytes) {
  const std::string temp = fmt::format("{}.tmp.{}", path, ::getpid());
  fault_point();
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(fmt::format("{}: cannot open for writing ({})", temp, why()));
  auto fail = [&](const char* what) {
    const std::string reason = why();
    ::close(fd);
    std::remove(temp.c_str());
    throw InputError(fmt::format("{}: cannot {} ({})", path, what, reason));
  };
  for (size_t done = 0; done < bytes.size();) {
    if (done > 0) fault_point();  // a file written in part
    const ssize_t n = ::write(fd, bytes.data() + done, std::min<size_t>(bytes.size() - done, 1 << 16));
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write");
    }
    done += static_cast<size_t>(n);
  }
  fault_point();
  if (::fsync(fd) != 0) fail("sync to disk");
  if (::close(fd) != 0) {
    const std::string reason = why();
    std::remove(temp.c_str());
    throw InputError(fmt::format("{}: cannot write ({})", path, reason));
  }
  fault_point();
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string reason = why();
    std::remove(temp.c_str());
    throw InputError(fmt::format("{}: cannot rename into place ({})", path, reason));
  }
  fault_point();
  sync_parent_folder(path);
}

std::string read_file(const std::string& path, std::size_t max_bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw InputError(fmt::format("{}: cannot open ({})", path, why()));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputError(fmt::format("{}: not a regular file", path));
  }
  if (static_cast<std::size_t>(st.st_size) > max_bytes) {
    ::close(fd);
    throw InputError(fmt::format("{}: {} bytes, more than the {} allowed", path, st.st_size,
                                 max_bytes));
  }
  std::string bytes(static_cast<size_t>(st.st_size), '\0');
  for (size_t done = 0; done < bytes.size();) {
    const ssize_t n = ::read(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string reason = n < 0 ? why() : "it shrank while being read";
      ::close(fd);
      throw InputError(fmt::format("{}: cannot read ({})", path, reason));
    }
    done += static_cast<size_t>(n);
  }
  ::close(fd);
  return bytes;
}

}  // namespace claydem::io
