#pragma once
// Results of a DEM run: HDF5 snapshots with an XDMF index beside them (ParaView opens
// snapshots.xdmf and shows the platelets as line segments), and a CSV log of the macroscopic
// state (docs/dem.md, "Output").
#include <cstdio>
#include <string>
#include <vector>

#include "dem/world.hpp"

namespace claydem::dem {

class SnapshotWriter {
 public:
  // Creates DIR/snapshots.h5 (replacing an old one) and DIR/snapshots.xdmf.
  explicit SnapshotWriter(const std::string& directory);
  ~SnapshotWriter();
  SnapshotWriter(const SnapshotWriter&) = delete;
  SnapshotWriter& operator=(const SnapshotWriter&) = delete;
  // Group /step_<n>: endpoints, segments, position, angle, length, velocity, force, torque,
  // contacts (i, j) and their normal forces; attributes time_s, step, cell size, stress.
  void write(const World& world);
  const std::string& h5_path() const { return h5_path_; }
  const std::string& xdmf_path() const { return xdmf_path_; }

 private:
  void write_xdmf() const;
  std::string h5_path_, xdmf_path_;
  long long file_ = -1;  // hid_t
  struct Entry {
    long step;
    double time_s;
    size_t platelets;
  };
  std::vector<Entry> entries_;
};

class CsvLog {
 public:
  static const char* header();
  explicit CsvLog(const std::string& path, const World& world);
  ~CsvLog();
  CsvLog(const CsvLog&) = delete;
  CsvLog& operator=(const CsvLog&) = delete;
  void write(const World& world, double initial_height_m);

 private:
  std::FILE* file_ = nullptr;
};

}  // namespace claydem::dem
