#include "data/kitti_io.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include <Eigen/Geometry>

#include "common/error.hpp"
#include "common/log.hpp"

namespace sp {
namespace fs = std::filesystem;

namespace {

std::string where(const std::string& path, std::size_t line) { return path + ":" + std::to_string(line); }

// Parses exactly `count` doubles from `text`; returns false when the count differs or a token is not a number.
bool parse_numbers(const std::string& text, std::size_t count, double* out) {
  std::istringstream is(text);
  std::size_t n = 0;
  std::string tok;
  while (is >> tok) {
    if (n == count) return false;
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0' || !std::isfinite(v)) return false;
    out[n++] = v;
  }
  return n == count;
}

bool blank(const std::string& s) { return s.find_first_not_of(" \t\r") == std::string::npos; }

// A line of a TUM file that holds no pose: blank, or a `#` comment.
bool no_pose(const std::string& s) { return blank(s) || s[s.find_first_not_of(" \t")] == '#'; }

std::ifstream open_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open file");
  return in;
}

std::ofstream create_text(const std::string& path) {
  const fs::path p(path);
  if (p.has_parent_path()) fs::create_directories(p.parent_path());
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot create file");
  return out;
}

}  // namespace

std::string frame_file_name(std::size_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06zu.bin", index);
  return buf;
}

PointCloud read_velodyne_bin(const std::string& path, BinFormat format, BinReadStats* stats) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw Error(path + ": cannot open scan");
  const auto bytes = static_cast<std::size_t>(in.tellg());
  const std::size_t stride = format == BinFormat::xyzi ? 16 : 12;
  if (bytes % stride != 0)
    throw Error(path + ": size " + std::to_string(bytes) + " bytes is not a multiple of the " +
                std::to_string(stride) + "-byte point size (wrong --xyz flag or truncated file?)");
  const std::size_t n = bytes / stride;
  std::vector<float> raw(n * stride / 4);
  in.seekg(0);
  if (n > 0 && !in.read(reinterpret_cast<char*>(raw.data()), std::streamsize(bytes)))
    throw Error(path + ": read failed");

  PointCloud cloud;
  cloud.reserve(n);
  std::size_t dropped = 0;
  const std::size_t fields = stride / 4;
  for (std::size_t i = 0; i < n; ++i) {
    const float* f = &raw[i * fields];
    PointXYZI p{f[0], f[1], f[2], fields == 4 ? f[3] : 0.f};
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(p.intensity)) {
      ++dropped;
      continue;
    }
    cloud.push_back(p);
  }
  if (dropped) log_warn(path + ": dropped " + std::to_string(dropped) + " non-finite points");
  if (n == 0) log_warn(path + ": empty scan");
  if (stats) *stats = {n, dropped};
  return cloud;
}

void write_velodyne_bin(const std::string& path, const PointCloud& cloud) {
  const fs::path p(path);
  if (p.has_parent_path()) fs::create_directories(p.parent_path());
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error(path + ": cannot create scan");
  out.write(reinterpret_cast<const char*>(cloud.data()), std::streamsize(cloud.size() * sizeof(PointXYZI)));
  if (!out) throw Error(path + ": write failed");
}

Calibration read_calib(const std::string& path) {
  auto in = open_text(path);
  Calibration c;
  bool has_tr = false;
  std::string line;
  for (std::size_t ln = 1; std::getline(in, line); ++ln) {
    if (blank(line)) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) throw Error(where(path, ln) + ": expected 'NAME: 12 numbers'");
    const std::string name = line.substr(0, colon);
    double v[12];
    if (!parse_numbers(line.substr(colon + 1), 12, v))
      throw Error(where(path, ln) + ": '" + name + "' needs exactly 12 finite numbers");
    if (name == "Tr" || name == "Tr_velo_to_cam") {
      std::array<double, 12> a;
      std::copy(v, v + 12, a.begin());
      c.Tr = pose_from_row_major(a);
      if (!is_rigid(c.Tr.linear()))
        throw Error(where(path, ln) + ": Tr is not a rigid transform (rotation not orthonormal)");
      has_tr = true;
    } else if (name.size() == 2 && name[0] == 'P' && name[1] >= '0' && name[1] <= '3') {
      const int k = name[1] - '0';
      for (int r = 0; r < 3; ++r)
        for (int col = 0; col < 4; ++col) c.P[k](r, col) = v[r * 4 + col];
      c.has_P[k] = true;
    }  // other keys (e.g. Tr_imu_to_velo) are legal in KITTI files and ignored
  }
  if (!has_tr) throw Error(path + ": no 'Tr:' line (velodyne -> camera 0 transform)");
  return c;
}

void write_calib(const std::string& path, const Calibration& c) {
  auto out = create_text(path);
  char buf[40];
  auto row = [&](const std::string& name, const Eigen::Matrix<double, 3, 4>& M) {
    out << name << ":";
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 4; ++col) {
        std::snprintf(buf, sizeof buf, " %.12e", M(r, col));
        out << buf;
      }
    out << "\n";
  };
  for (int k = 0; k < 4; ++k)
    if (c.has_P[k]) row("P" + std::to_string(k), c.P[k]);
  row("Tr", c.Tr.matrix().topRows<3>());
  if (!out) throw Error(path + ": write failed");
}

std::vector<double> read_times(const std::string& path) {
  auto in = open_text(path);
  std::vector<double> t;
  std::string line;
  for (std::size_t ln = 1; std::getline(in, line); ++ln) {
    if (blank(line)) continue;
    double v;
    if (!parse_numbers(line, 1, &v)) throw Error(where(path, ln) + ": expected one timestamp");
    if (!t.empty() && v < t.back()) throw Error(where(path, ln) + ": timestamps must not decrease");
    t.push_back(v);
  }
  return t;
}

void write_times(const std::string& path, const std::vector<double>& times) {
  auto out = create_text(path);
  char buf[32];
  for (double t : times) {
    std::snprintf(buf, sizeof buf, "%e\n", t);
    out << buf;
  }
  if (!out) throw Error(path + ": write failed");
}

std::vector<std::size_t> read_frame_indices(const std::string& path) {
  auto in = open_text(path);
  std::vector<std::size_t> out;
  std::string line;
  for (std::size_t ln = 1; std::getline(in, line); ++ln) {
    if (blank(line)) continue;
    std::istringstream is(line);
    long long v;
    std::string rest;
    if (!(is >> v) || (is >> rest) || v < 0) throw Error(where(path, ln) + ": expected one non-negative frame index");
    if (!out.empty() && std::size_t(v) <= out.back()) throw Error(where(path, ln) + ": frame indices must increase");
    out.push_back(std::size_t(v));
  }
  return out;
}

std::vector<Pose> read_poses(const std::string& path, double rigid_tol) {
  auto in = open_text(path);
  std::vector<Pose> poses;
  std::string line;
  for (std::size_t ln = 1; std::getline(in, line); ++ln) {
    if (blank(line)) continue;
    std::array<double, 12> v;
    if (!parse_numbers(line, 12, v.data()))
      throw Error(where(path, ln) + ": expected 12 finite numbers (row-major 3x4 pose)");
    Pose T = pose_from_row_major(v);
    if (!is_rigid(T.linear(), rigid_tol)) throw Error(where(path, ln) + ": rotation is not orthonormal");
    T.linear() = nearest_rotation(T.linear());  // remove the rounding of the text format
    poses.push_back(T);
  }
  return poses;
}

void write_poses(const std::string& path, const std::vector<Pose>& poses) {
  PoseFileWriter w(path);
  for (const auto& T : poses) w.write(T);
}

PoseFormat pose_format_from_name(const std::string& name) {
  if (name == "kitti") return PoseFormat::kitti;
  if (name == "tum") return PoseFormat::tum;
  throw Error("pose format '" + name + "': expected kitti or tum");
}

const char* to_string(PoseFormat format) { return format == PoseFormat::kitti ? "kitti" : "tum"; }

PoseFormat detect_pose_format(const std::string& path) {
  auto in = open_text(path);
  std::string line;
  for (std::size_t ln = 1; std::getline(in, line); ++ln) {
    if (no_pose(line)) continue;
    std::istringstream is(line);
    std::size_t columns = 0;
    for (std::string tok; is >> tok;) ++columns;
    if (columns == 12) return PoseFormat::kitti;
    if (columns == 8) return PoseFormat::tum;
    throw Error(where(path, ln) + ": " + std::to_string(columns) +
                " columns: neither a KITTI pose (12 numbers) nor a TUM pose (t tx ty tz qx qy qz qw)");
  }
  throw Error(path + ": no pose in the file");
}

StampedPoses read_tum_poses(const std::string& path, double rigid_tol) {
  auto in = open_text(path);
  StampedPoses out;
  std::string line;
  for (std::size_t ln = 1; std::getline(in, line); ++ln) {
    if (no_pose(line)) continue;
    std::array<double, 8> v;
    if (!parse_numbers(line, 8, v.data()))
      throw Error(where(path, ln) + ": expected 8 finite numbers (TUM: t tx ty tz qx qy qz qw)");
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > rigid_tol)
      throw Error(where(path, ln) + ": quaternion norm " + std::to_string(q.norm()) + " is not 1");
    Pose T = Pose::Identity();
    T.linear() = q.normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    out.times.push_back(v[0]);
    out.poses.push_back(T);
  }
  return out;
}

std::string format_tum_pose(double time, const Pose& T) {
  const Eigen::Quaterniond q(T.linear());
  const Eigen::Vector3d& t = T.translation();
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.9f %.9e %.9e %.9e %.9e %.9e %.9e %.9e", time, t.x(), t.y(), t.z(), q.x(), q.y(),
                q.z(), q.w());
  return buf;
}

PoseFileWriter::PoseFileWriter(const std::string& path, PoseFormat format)
    : path_(path), format_(format), out_(create_text(path)) {}

void PoseFileWriter::write(const Pose& T, double time) {
  out_ << (format_ == PoseFormat::kitti ? format_kitti_pose(T) : format_tum_pose(time, T)) << '\n';
  out_.flush();
  if (!out_) throw Error(path_ + ": write failed");
}

}  // namespace sp
