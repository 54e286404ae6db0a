#pragma once
// Writes a file under a temporary name and renames it into place on commit(), so a reader never
// sees half a file and a failed run leaves none.
#include <fstream>
#include <string>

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

}  // namespace claydem::io
