#include "case/result_folder.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "io/atomic_file.hpp"
#include "core/error.hpp"

namespace claydem::cases {
namespace fs = std::filesystem;

namespace {
constexpr char kManifestName[] = ".claydem-results";
constexpr char kLockName[] = ".claydem-lock";
constexpr char kManifestHeader[] = "claydem result folder v1";

std::string canonical_or_same(const std::string& path) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  return ec ? path : p.string();
}

// Whether out holds nothing but what a run leaves while it has not yet written anything: its
// lock (an earlier, refused or killed process may have made it).
bool empty_but_lock(const std::string& out) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out, ec)) {
    if (e.path().filename() != kLockName) return false;
  }
  return true;
}
}  // namespace

std::string manifest_path(const std::string& out) { return out + "/" + kManifestName; }

bool read_manifest(const std::string& out, ResultManifest& m) {
  const std::string path = manifest_path(out);
  std::error_code ec;
  if (!fs::exists(path, ec)) return false;
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line) || line != kManifestHeader) {
    throw InputError(fmt::format(
        "{}: not a claydem result manifest (its first line must read '{}'); the folder's "
        "contents are left as they are: give another --out",
        path, kManifestHeader));
  }
  m = {};
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.rfind("case ", 0) == 0) {
      m.case_file = line.substr(5);
    } else if (line.rfind("folder ", 0) == 0) {
      const std::string name = line.substr(7);
      // A name inside the folder, nothing that reaches out of it.
      if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos) {
        throw InputError(fmt::format("{}:{}: bad folder name '{}' (a name inside the result "
                                     "folder, without '/')",
                                     path, number, name));
      }
      m.folders.push_back(name);
    } else if (!line.empty()) {
      throw InputError(fmt::format("{}:{}: unknown line '{}' (allowed: 'case PATH', 'folder NAME')",
                                   path, number, line.substr(0, 80)));
    }
  }
  if (m.case_file.empty()) throw InputError(fmt::format("{}: names no case", path));
  return true;
}

void write_manifest(const std::string& out, const ResultManifest& m) {
  io::AtomicFile f(manifest_path(out));
  f.stream() << kManifestHeader << "\ncase " << m.case_file << "\n";
  for (const auto& name : m.folders) f.stream() << "folder " << name << "\n";
  f.commit();
}

void check_result_folder(const std::string& out, const std::string& case_file,
                         bool default_folder) {
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (!fs::is_directory(out, ec)) {
    throw InputError(fmt::format("{}: the result folder is a file; give a folder with --out", out));
  }
  ResultManifest m;
  if (read_manifest(out, m)) {
    if (m.case_file != canonical_or_same(case_file)) {
      throw InputError(fmt::format(
          "{} holds the results of another case ({}, by its manifest {}); nothing was changed: "
          "give this case its own folder with --out",
          out, m.case_file, manifest_path(out)));
    }
    return;
  }
  if (default_folder || empty_but_lock(out)) return;
  throw InputError(fmt::format(
      "{} is not empty and is not a claydem result folder (it has no {}); nothing was changed: "
      "give a new or empty folder with --out",
      out, kManifestName));
}

std::vector<std::string> owned_folders(const std::string& out, bool default_folder) {
  ResultManifest m;
  if (read_manifest(out, m)) return m.folders;
  std::vector<std::string> names;
  std::error_code ec;
  if (!default_folder || !fs::is_directory(out, ec)) return names;
  // A case's default folder written before manifests: its variant folders are those holding
  // a claydem checkpoint.
  for (const auto& e : fs::directory_iterator(out, ec)) {
    if (e.is_directory() && fs::exists(e.path() / "checkpoint" / "progress.bin")) {
      names.push_back(e.path().filename().string());
    }
  }
  return names;
}

ResultFolderLock::ResultFolderLock(const std::string& out) {
  const std::string path = out + "/" + kLockName;
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw InputError(fmt::format("{}: cannot open the result folder's lock ({})", path,
                                 std::strerror(errno)));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    char pid[32] = {0};
    const ssize_t n = ::pread(fd_, pid, sizeof pid - 1, 0);
    ::close(fd_);
    fd_ = -1;
    std::string who = n > 0 ? std::string(pid, static_cast<size_t>(n)) : "";
    while (!who.empty() && (who.back() == '\n' || who.back() == ' ')) who.pop_back();
    throw InputError(fmt::format("another claydem (pid {}) is running in {}; wait for it to end",
                                 who.empty() ? "unknown" : who, out));
  }
  const std::string me = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t w = ::pwrite(fd_, me.data(), me.size(), 0);
  }
}

ResultFolderLock::~ResultFolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

}  // namespace claydem::cases
