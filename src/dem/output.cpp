#include "dem/output.hpp"

#include <fmt/format.h>
#include <hdf5.h>

#include <cmath>
#include <fstream>

#include "io/hdf5.hpp"
#include "core/error.hpp"

namespace claydem::dem {
namespace {

using io::h5::attribute;

void write_dataset(hid_t group, const char* name, const void* data, hid_t type, hsize_t rows,
                   hsize_t cols) {
  if (type == H5T_NATIVE_INT) {
    io::h5::write(group, name, static_cast<const int*>(data), rows, cols);
  } else {
    io::h5::write(group, name, static_cast<const double*>(data), rows, cols);
  }
}

std::string group_name(long step) {
  return fmt::format("step_{:010d}", step);
}

}  // namespace

SnapshotWriter::SnapshotWriter(const std::string& dir)
    : h5_path_(dir + "/snapshots.h5"), xdmf_path_(dir + "/snapshots.xdmf") {
  file_ = H5Fcreate(h5_path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) throw InputError(fmt::format("{}: cannot create the HDF5 file", h5_path_));
}

SnapshotWriter::~SnapshotWriter() {
  if (file_ >= 0) H5Fclose(file_);
}

void SnapshotWriter::write(const World& w) {
  const auto& p = w.platelets();
  const size_t n = p.size();
  std::vector<double> ends(4 * n), pos(2 * n), vel(2 * n), force(2 * n);
  std::vector<int> segments(2 * n);
  for (size_t i = 0; i < n; ++i) {
    const Segment s = p.segment(i);
    const Vec2 a = s.point(-s.half_length_m), b = s.point(s.half_length_m);
    ends[4 * i] = a.x();
    ends[4 * i + 1] = a.y();
    ends[4 * i + 2] = b.x();
    ends[4 * i + 3] = b.y();
    segments[2 * i] = static_cast<int>(2 * i);
    segments[2 * i + 1] = static_cast<int>(2 * i + 1);
    pos[2 * i] = p.position_m[i].x();
    pos[2 * i + 1] = p.position_m[i].y();
    vel[2 * i] = p.velocity_m_per_s[i].x();
    vel[2 * i + 1] = p.velocity_m_per_s[i].y();
    force[2 * i] = p.force_n_per_m[i].x();
    force[2 * i + 1] = p.force_n_per_m[i].y();
  }
  std::vector<int> contacts;
  for (const auto& pair : w.neighbors().pairs) {
    if (pair.history.active[0] || pair.history.active[1]) {
      contacts.push_back(static_cast<int>(pair.i));
      contacts.push_back(static_cast<int>(pair.j));
    }
  }
  const std::string name = group_name(w.step_count());
  const hid_t g = H5Gcreate2(file_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0) throw InputError(fmt::format("{}: cannot create group {}", h5_path_, name));
  write_dataset(g, "endpoints_m", ends.data(), H5T_NATIVE_DOUBLE, 2 * n, 2);
  write_dataset(g, "segments", segments.data(), H5T_NATIVE_INT, n, 2);
  write_dataset(g, "position_m", pos.data(), H5T_NATIVE_DOUBLE, n, 2);
  write_dataset(g, "angle_rad", p.angle_rad.data(), H5T_NATIVE_DOUBLE, n, 1);
  write_dataset(g, "length_m", p.length_m.data(), H5T_NATIVE_DOUBLE, n, 1);
  write_dataset(g, "velocity_m_per_s", vel.data(), H5T_NATIVE_DOUBLE, n, 2);
  write_dataset(g, "force_n_per_m", force.data(), H5T_NATIVE_DOUBLE, n, 2);
  write_dataset(g, "torque_n", p.torque_n.data(), H5T_NATIVE_DOUBLE, n, 1);
  write_dataset(g, "contacts", contacts.data(), H5T_NATIVE_INT, contacts.size() / 2, 2);
  attribute(g, "time_s", w.time_s());
  attribute(g, "step", static_cast<double>(w.step_count()));
  attribute(g, "cell_width_m", w.cell().width_m);
  attribute(g, "cell_height_m", w.cell().height_m);
  attribute(g, "sigma_yy_pa", w.stress().yy);
  attribute(g, "sigma_xx_pa", w.stress().xx);
  attribute(g, "thickness_m", w.thickness_m());
  H5Gclose(g);
  H5Fflush(file_, H5F_SCOPE_GLOBAL);
  entries_.push_back({w.step_count(), w.time_s(), n});
  write_xdmf();
}

void SnapshotWriter::write_xdmf() const {
  const std::string h5 = "snapshots.h5";  // relative: the pair can be moved together
  std::string x =
      "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
      "  <Grid Name=\"platelets\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& e : entries_) {
    const std::string g = group_name(e.step);
    x += fmt::format(
        "   <Grid Name=\"{0}\" GridType=\"Uniform\">\n    <Time Value=\"{1:.17g}\"/>\n"
        "    <Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" "
        "NumberOfElements=\"{2}\">\n"
        "     <DataItem Format=\"HDF\" NumberType=\"Int\" Dimensions=\"{2} "
        "2\">{3}:/{0}/segments</DataItem>\n"
        "    </Topology>\n    <Geometry GeometryType=\"XY\">\n"
        "     <DataItem Format=\"HDF\" NumberType=\"Float\" Precision=\"8\" Dimensions=\"{4} "
        "2\">{3}:/{0}/endpoints_m</DataItem>\n"
        "    </Geometry>\n",
        g, e.time_s, e.platelets, h5, 2 * e.platelets);
    for (const auto& [attr, dims] :
         {std::pair{"angle_rad", ""}, std::pair{"length_m", ""}, std::pair{"torque_n", ""}}) {
      x += fmt::format(
          "    <Attribute Name=\"{0}\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
          "     <DataItem Format=\"HDF\" NumberType=\"Float\" Precision=\"8\" "
          "Dimensions=\"{1}{2}\">{3}:/{4}/{0}</DataItem>\n"
          "    </Attribute>\n",
          attr, e.platelets, dims, h5, g);
    }
    x += "   </Grid>\n";
  }
  x += "  </Grid>\n </Domain>\n</Xdmf>\n";
  const std::string tmp = xdmf_path_ + ".tmp";
  {
    std::ofstream o(tmp, std::ios::trunc);
    o << x;
    if (!o) throw InputError(fmt::format("{}: write failed", tmp));
  }
  std::rename(tmp.c_str(), xdmf_path_.c_str());
}

const char* CsvLog::header() {
  return "step,time_s,strain_yy,cell_height_m,sigma_xx_pa,sigma_yy_pa,sigma_xy_pa,void_ratio,"
         "kinetic_energy_j_per_m,coordination,unbalanced_force_ratio,list_rebuilds";
}

CsvLog::CsvLog(const std::string& path, const World& w) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw InputError(fmt::format("{}: cannot open the log for writing", path));
  // The run's numerics as comment lines, so the log says how it was made.
  fmt::print(file_,
             "# claydem DEM log: {} platelets, thickness {:.6g} m, dt {:.6g} s, "
             "time_step_factor {:.6g}, mass_scale {:.6g}\n",
             w.platelets().size(), w.thickness_m(), w.time_step_s(), w.numerics().time_step_factor,
             w.numerics().mass_scale);
  fmt::print(file_, "{}\n", header());
  std::fflush(file_);
}

CsvLog::~CsvLog() {
  if (file_) std::fclose(file_);
}

void CsvLog::write(const World& w, double h0) {
  const auto& s = w.stress();
  fmt::print(file_, "{},{},{},{},{},{},{},{},{},{},{},{}\n", w.step_count(), w.time_s(),
             std::log(w.cell().height_m / h0), w.cell().height_m, s.xx, s.yy, s.xy, w.void_ratio(),
             w.platelets().kinetic_energy_j_per_m(), w.coordination(), w.unbalanced_force_ratio(),
             w.neighbors().builds);
  std::fflush(file_);
}

}  // namespace claydem::dem
