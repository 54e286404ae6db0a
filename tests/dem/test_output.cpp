// Snapshots read back from HDF5 hold what the world held; the XDMF index names them; the log
// has its header and one row per write.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "dem/generation.hpp"
#include "dem/output.hpp"

using namespace claydem::dem;

TEST(Output, SnapshotsRoundTripAndXdmfIndexesThem) {
  const auto dir = std::filesystem::temp_directory_path() / "claydem_output_test";
  std::filesystem::create_directories(dir);
  std::mt19937_64 rng(3);
  PeriodicCell cell{100e-9, 100e-9};
  LengthDistribution lengths;
  lengths.a = 10e-9;
  auto p = random_sequential(40, cell, 1e-9, lengths, Orientation{}, rng);
  World w(p, cell, 1e-9, 2750, ContactLaw{}, Numerics{});
  {
    SnapshotWriter snaps(dir.string());
    CsvLog log((dir / "log.csv").string(), w);
    snaps.write(w);
    log.write(w, cell.height_m);
    w.run(10);
    snaps.write(w);
    log.write(w, cell.height_m);
  }
  const hid_t f = H5Fopen((dir / "snapshots.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, "/step_0000000010/angle_rad", H5P_DEFAULT);
  ASSERT_GE(d, 0);
  std::vector<double> angle(40);
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, angle.data());
  H5Dclose(d);
  const hid_t e = H5Dopen2(f, "/step_0000000010/endpoints_m", H5P_DEFAULT);
  std::vector<double> ends(160);
  H5Dread(e, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, ends.data());
  H5Dclose(e);
  H5Fclose(f);
  for (size_t i = 0; i < 40; ++i) {
    EXPECT_EQ(angle[i], w.platelets().angle_rad[i]);
    // The two ends are one length apart and centred on the platelet.
    const double dx = ends[4 * i + 2] - ends[4 * i], dy = ends[4 * i + 3] - ends[4 * i + 1];
    EXPECT_NEAR(std::hypot(dx, dy), w.platelets().length_m[i], 1e-18);
    EXPECT_NEAR(0.5 * (ends[4 * i] + ends[4 * i + 2]), w.platelets().position_m[i].x(), 1e-18);
  }
  std::ifstream x(dir / "snapshots.xdmf");
  std::stringstream xs;
  xs << x.rdbuf();
  EXPECT_NE(xs.str().find("snapshots.h5:/step_0000000000/endpoints_m"), std::string::npos);
  EXPECT_NE(xs.str().find("snapshots.h5:/step_0000000010/segments"), std::string::npos);
  EXPECT_NE(
      xs.str().find("TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"40\""),
      std::string::npos);
  std::ifstream log(dir / "log.csv");
  std::string line;
  int rows = 0;
  bool header = false;
  while (std::getline(log, line)) {
    if (line == CsvLog::header())
      header = true;
    else if (!line.empty() && line[0] != '#')
      ++rows;
  }
  EXPECT_TRUE(header);
  EXPECT_EQ(rows, 2);
  std::filesystem::remove_all(dir);
}
