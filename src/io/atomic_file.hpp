#pragma once
// Writes a file under a temporary name (the path plus ".tmp.<pid>") and renames it into place
// on commit(), after fsync of the file and then of its folder: a reader never sees half a file,
// a failed or killed run leaves none in place, and a committed file survives a power loss.
// Failures name the file and say why (errno's text, "No space left on device" for a full disk),
// and remove the partial temporary.
#include <fstream>
#include <string>
#include <string_view>

namespace claydem::io {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();  // removes the temporary file unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  std::ofstream& stream() { return out_; }
  void commit();

 private:
  std::string path_, temp_;
  std::ofstream out_;
  bool committed_ = false;
};

// The same for bytes already in memory, written with POSIX calls so that every failure has its
// errno: temporary, write, fsync, rename, fsync of the folder.
void write_file_atomic(const std::string& path, std::string_view bytes);

// A whole file's bytes; InputError naming the file and errno if it cannot be read, or if it
// is larger than max_bytes or not a regular file.
std::string read_file(const std::string& path, std::size_t max_bytes = std::size_t(1) << 34);

// fsync of the folder holding path (what makes a rename inside it durable).
void sync_parent_folder(const std::string& path);

// A test hook for crash consistency: with CLAYDEM_FAULT_KILL_AT=N in the environment, the N-th
// call in the process (counting from 1) kills it with SIGKILL, as a power cut or kill -9
// would. write_file_atomic calls it before each of its steps, and the checkpoint before each of
// its renames. Without the variable it does nothing.
void fault_point();

}  // namespace claydem::io
