#pragma once
// Who owns a result folder (docs/user-guide.md, "Result folders"). A run records in its folder a
// manifest, `.claydem-results`: the case file it ran and the variant folders it made there. A
// later run of the same case may replace exactly those; anything else in the folder, and any
// folder that holds another case's results or files claydem did not record, is left alone and
// the run is refused (InputError, exit 2) with the reason. Also the folder's lock: one claydem
// process at a time works in a result folder.
#include <string>
#include <vector>

namespace claydem::cases {

struct ResultManifest {
  std::string case_file;             // canonical path of the case.toml that ran here
  std::vector<std::string> folders;  // variant folders (names inside the result folder)
};

// The manifest's path in a result folder.
std::string manifest_path(const std::string& out);

// Reads out's manifest; false if there is none. A damaged one is an InputError naming it.
bool read_manifest(const std::string& out, ResultManifest& m);

// Writes out's manifest (atomically).
void write_manifest(const std::string& out, const ResultManifest& m);

// Checks, before anything is written, that a run of case_file may work in out: out does not
// exist, is empty, holds a manifest of this case file, or is the case's own default folder
// (CASE_DIR/results) from a claydem that wrote no manifest. Otherwise an InputError that says
// whose results are there, or that out holds files claydem did not record writing.
void check_result_folder(const std::string& out, const std::string& case_file,
                         bool default_folder);

// The variant folders a new run of this case may remove from out (the ones its manifest lists;
// for a default folder without a manifest, the subfolders holding a claydem checkpoint).
std::vector<std::string> owned_folders(const std::string& out, bool default_folder);

// Holds an exclusive lock on out (flock on out/.claydem-lock, released by the kernel if the
// process dies). Another process already holding it: InputError "another claydem (pid N) is
// running in OUT".
class ResultFolderLock {
 public:
  explicit ResultFolderLock(const std::string& out);
  ~ResultFolderLock();
  ResultFolderLock(const ResultFolderLock&) = delete;
  ResultFolderLock& operator=(const ResultFolderLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace claydem::cases
