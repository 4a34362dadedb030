#include "data/cloud_file.hpp"

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <system_error>

#include "common/error.hpp"

namespace sp {

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

}  // namespace

CloudFormat cloud_format_of(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".pcd") return CloudFormat::pcd;
  if (ext == ".ply") return CloudFormat::ply;
  throw Error(path + ": unknown point-cloud format '" + ext + "' (give a .pcd or .ply file name)");
}

void write_cloud(const std::string& path, const PointCloud& cloud) {
  const CloudFormat format = cloud_format_of(path);
  pcl::PointCloud<pcl::PointXYZI> out;
  out.resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    pcl::PointXYZI& q = out[i];
    q.x = cloud[i].x, q.y = cloud[i].y, q.z = cloud[i].z, q.intensity = cloud[i].intensity;
  }
  out.width = std::uint32_t(cloud.size());
  out.height = 1;
  out.is_dense = true;
  const std::filesystem::path target(path);
  if (target.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(target.parent_path(), ec);
  }
  const std::string partial = path + ".partial";
  // PCL's writers report failure by return code or by pcl::IOException, depending on the cause.
  int rc = -1;
  try {
    rc = format == CloudFormat::pcd ? pcl::io::savePCDFileBinary(partial, out)
                                    : pcl::PLYWriter().write(partial, out, /*binary=*/true, /*use_camera=*/false);
  } catch (const std::exception& e) {
    std::error_code ec;
    std::filesystem::remove(partial, ec);
    throw Error(path + ": cannot write (" + e.what() + ")");
  }
  if (rc != 0) {
    std::error_code ec;
    std::filesystem::remove(partial, ec);
    throw Error(path + ": cannot write");
  }
  std::error_code ec;
  std::filesystem::rename(partial, path, ec);
  if (ec) throw Error(path + ": cannot rename " + partial + " into place (" + ec.message() + ")");
}

PointCloud read_cloud(const std::string& path) {
  const CloudFormat format = cloud_format_of(path);
  if (!std::filesystem::is_regular_file(path)) throw Error(path + ": no such file");
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  try {
    rc = format == CloudFormat::pcd ? pcl::PCDReader().read(path, blob) : pcl::PLYReader().read(path, blob);
  } catch (const std::exception& e) {
    throw Error(path + ": cannot read (" + e.what() + ")");
  }
  if (rc != 0) throw Error(path + ": cannot read as " + (format == CloudFormat::pcd ? "PCD" : "PLY"));
  const bool has_intensity = std::any_of(blob.fields.begin(), blob.fields.end(),
                                         [](const pcl::PCLPointField& f) { return f.name == "intensity"; });
  PointCloud cloud;
  if (has_intensity) {
    pcl::PointCloud<pcl::PointXYZI> in;
    pcl::fromPCLPointCloud2(blob, in);
    cloud.reserve(in.size());
    for (const auto& p : in) cloud.push_back({p.x, p.y, p.z, p.intensity});
  } else {
    pcl::PointCloud<pcl::PointXYZ> in;
    pcl::fromPCLPointCloud2(blob, in);
    cloud.reserve(in.size());
    for (const auto& p : in) cloud.push_back({p.x, p.y, p.z, 0.f});
  }
  return cloud;
}

}  // namespace sp
