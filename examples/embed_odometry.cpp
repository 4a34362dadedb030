// embed_odometry: the StickyPillars odometry inside another program, built against the installed package
// (examples/CMakeLists.txt, docs/embedding.md). Scans from memory in, poses out:
//   embed_odometry SCAN.bin...   (KITTI velodyne scans, in driving order)
// Prints one line a scan: T_w_curr, the scan's LiDAR frame in the first scan's, as KITTI's 12 numbers.
#include <cstdio>
#include <fstream>
#include <string>

#include "common/error.hpp"
#include "pipeline/odometry_pipeline.hpp"

// A KITTI .bin holds float32 x y z reflectance, the layout of sp::PointXYZI; a driver's buffer is copied
// into an sp::PointCloud the same way.
static sp::PointCloud read_scan(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw sp::Error("cannot open '" + path + "'");
  sp::PointCloud cloud(std::size_t(in.tellg()) / sizeof(sp::PointXYZI));
  in.seekg(0).read(reinterpret_cast<char*>(cloud.data()), std::streamsize(cloud.size() * sizeof(sp::PointXYZI)));
  if (!in) throw sp::Error("cannot read '" + path + "'");
  return cloud;
}

int main(int argc, char** argv) {
  try {
    sp::PipelineConfig cfg;  // sp_odom's defaults: A-LOAM features and mapping, the StickyPillars front-end
#ifdef SP_EXAMPLE_WEIGHTS
    cfg.stickypillars.weights = SP_EXAMPLE_WEIGHTS;  // the package's copy (StickyPillarsOdometry_WEIGHTS)
#endif
    sp::OdometryPipeline pipeline(cfg);
    for (int i = 1; i < argc; ++i) {
      const Eigen::Matrix4d T = pipeline.process(read_scan(argv[i])).T_w_curr.matrix();
      for (int k = 0; k < 12; ++k) std::printf(k ? " %.12e" : "%.12e", T(k / 4, k % 4));
      std::printf("\n");
    }
    return 0;
  } catch (const std::exception& e) {  // sp::Error: a bad scan, config or weight file, named
    std::fprintf(stderr, "embed_odometry: %s\n", e.what());
    return 1;
  }
}
