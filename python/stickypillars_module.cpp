// stickypillars: the Python API (docs/embedding.md). The odometry pipeline of sp_odom and the matcher of
// sp_match over numpy arrays:
//   odo = stickypillars.Odometry(config=None, weights=None, frame_skip=1, map_leaf=0.2)
//   T = odo.register_frame(points)   # (N, 4) or (N, 3) float32; 4x4 float64 T_w_curr, LiDAR frame of scan 0
//   odo.poses, odo.map()             # (K, 4, 4) float64, (M, 4) float32
//   stickypillars.match(a, b, weights=None, config=None, elevation_correction=0.205)
//                                    # dict: status, matches, inliers, T_a_b, ...
// The GIL is released while the C++ computes. A bad array or argument raises ValueError naming it; the
// pipeline's own sp::Error while computing raises RuntimeError with its message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "apps/odom_config.hpp"
#include "common/config.hpp"
#include "common/error.hpp"
#include "data/elevation_correction.hpp"
#include "matcher/stickypillars.hpp"
#include "pipeline/odometry_pipeline.hpp"

namespace py = pybind11;

namespace {

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// A scan from Python: an (N, 4) x y z reflectance or (N, 3) x y z array (reflectance 0), float32 or any real
// or integer dtype converted to it. Everything else is a ValueError naming `name`: the pipeline would take a
// NaN for a point and a string array for garbage.
sp::PointCloud to_cloud(const py::handle& obj, const char* name) {
  const py::array any = py::array::ensure(obj);
  if (!any) throw py::value_error(std::string(name) + ": expected a numpy array of points, got " +
                                  std::string(py::str(py::type::of(obj).attr("__name__"))));
  const char kind = any.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::value_error(std::string(name) + ": expected a real-valued array (float32), got dtype " +
                          std::string(py::str(any.dtype())));
  if (any.ndim() != 2 || (any.shape(1) != 3 && any.shape(1) != 4))
    throw py::value_error(std::string(name) + ": expected an (N, 4) x y z reflectance or (N, 3) x y z array, got shape " +
                          shape_of(any));
  // A wider float beyond float32's range would become inf in the cast (numpy warns): refused by its value.
  if (kind == 'f' && any.itemsize() > 4) {
    const auto wide = py::array_t<double, py::array::forcecast>::ensure(any);
    const auto w = wide.unchecked<2>();
    for (py::ssize_t i = 0; i < w.shape(0); ++i)
      for (py::ssize_t c = 0; c < w.shape(1); ++c)
        if (std::isfinite(w(i, c)) && std::abs(w(i, c)) > double(std::numeric_limits<float>::max()))
          throw py::value_error(std::string(name) + ": row " + std::to_string(i) + " column " + std::to_string(c) +
                                " is " + py::str(py::float_(w(i, c))).cast<std::string>() +
                                ", outside float32's range");
  }
  const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(any);
  if (!a) throw py::value_error(std::string(name) + ": cannot convert dtype " + std::string(py::str(any.dtype())) + " to float32");
  const py::ssize_t n = a.shape(0), cols = a.shape(1);
  const float* p = a.data();
  sp::PointCloud cloud(static_cast<std::size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i) {
    const float* row = p + i * cols;
    for (py::ssize_t c = 0; c < cols; ++c)
      if (!std::isfinite(row[c]))
        throw py::value_error(std::string(name) + ": row " + std::to_string(i) + " column " + std::to_string(c) +
                              " is " + (std::isnan(row[c]) ? "NaN" : "infinite") + " (every value must be finite)");
    cloud[std::size_t(i)] = {row[0], row[1], row[2], cols == 4 ? row[3] : 0.f};
  }
  return cloud;
}

// A path argument: None -> "" (the default), else str or os.PathLike.
std::string path_arg(const py::object& o) {
  if (o.is_none()) return {};
  return py::str(py::module_::import("os").attr("fspath")(o));
}

py::array_t<double> to_numpy(const sp::Pose& T) {
  py::array_t<double> out({4, 4});
  auto m = out.mutable_unchecked<2>();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = T.matrix()(r, c);
  return out;
}

class Odometry {
 public:
  Odometry(const py::object& config, const py::object& weights, long frame_skip, double map_leaf) {
    if (frame_skip < 1) throw py::value_error("frame_skip: must be >= 1, got " + std::to_string(frame_skip));
    if (!(map_leaf > 0) || !std::isfinite(map_leaf))
      throw py::value_error("map_leaf: must be a finite voxel side > 0 (m), got " + std::to_string(map_leaf));
    try {  // sp_odom's order: the config file, then the weights over its stickypillars.weights
      sp::OdomConfig cfg = sp::load_config<sp::OdomConfig>(path_arg(config));
      if (const std::string w = path_arg(weights); !w.empty()) cfg.pipeline.stickypillars.weights = w;
      pipeline_ = std::make_unique<sp::OdometryPipeline>(cfg.pipeline, std::size_t(frame_skip));
      pipeline_->keep_map(map_leaf);
    } catch (const sp::Error& e) {
      throw py::value_error(e.what());
    }
  }

  py::array_t<double> register_frame(const py::handle& points) {
    const sp::PointCloud cloud = to_cloud(points, "points");
    sp::Pose T;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);  // one pipeline: frames from two threads are taken in turn
      T = pipeline_->process(cloud).T_w_curr;
      poses_.push_back(T);
    }
    return to_numpy(T);
  }

  py::array_t<double> poses() {
    std::vector<sp::Pose> poses;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      poses = poses_;
    }
    py::array_t<double> out({py::ssize_t(poses.size()), py::ssize_t(4), py::ssize_t(4)});
    auto m = out.mutable_unchecked<3>();
    for (std::size_t k = 0; k < poses.size(); ++k)
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m(py::ssize_t(k), r, c) = poses[k].matrix()(r, c);
    return out;
  }

  py::array_t<float> map() {
    sp::PointCloud points;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      points = pipeline_->kept_map()->points();
    }
    py::array_t<float> out({py::ssize_t(points.size()), py::ssize_t(4)});
    if (!points.empty()) std::memcpy(out.mutable_data(), points.data(), points.size() * sizeof(sp::PointXYZI));
    return out;
  }

  std::size_t frames() {
    std::lock_guard<std::mutex> lock(mutex_);
    return poses_.size();
  }

 private:
  std::mutex mutex_;
  std::unique_ptr<sp::OdometryPipeline> pipeline_;
  std::vector<sp::Pose> poses_;
};

// sp_match A B [--weights W] [--config C] [--elevation-correction DEG] --json: the same result, as a dict.
py::dict match(const py::handle& a_obj, const py::handle& b_obj, const py::object& weights, const py::object& config,
               double elevation_correction) {
  if (!(std::abs(elevation_correction) <= sp::kMaxElevationCorrectionDeg)) {
    std::ostringstream msg;
    msg << "elevation_correction: " << elevation_correction << " deg is outside -" << sp::kMaxElevationCorrectionDeg
        << ".." << sp::kMaxElevationCorrectionDeg;
    throw py::value_error(msg.str());
  }
  sp::PointCloud a = to_cloud(a_obj, "a"), b = to_cloud(b_obj, "b");
  sp::correct_elevation(a, elevation_correction);
  sp::correct_elevation(b, elevation_correction);
  std::unique_ptr<sp::StickyPillarsMatcher> matcher;
  try {
    const sp::MatcherConfig cfg = sp::load_config<sp::MatcherConfig>(path_arg(config));
    matcher = std::make_unique<sp::StickyPillarsMatcher>(cfg, sp::weights_or_default(path_arg(weights), "weights"));
  } catch (const sp::Error& e) {
    throw py::value_error(e.what());
  }
  sp::MatchResult r;
  {
    py::gil_scoped_release release;
    r = matcher->match(a, b);
  }
  py::dict d;
  d["status"] = sp::to_string(r.status);
  d["matches"] = r.matches.size();
  d["inliers"] = r.inliers;
  d["T_a_b"] = to_numpy(r.T_a_b);  // identity unless status is "ok"
  d["inlier_rmse"] = r.inlier_rmse;
  d["keypoints_a"] = r.keypoints_a.size();
  d["keypoints_b"] = r.keypoints_b.size();
  return d;
}

}  // namespace

PYBIND11_MODULE(stickypillars, m) {
  m.doc() = "StickyPillars LiDAR odometry and matching over numpy arrays (docs/embedding.md)";
  // sp::Error while computing (the arguments' errors are ValueError before this).
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const sp::Error& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });

  py::class_<Odometry>(m, "Odometry",
                       "sp_odom's pipeline, one scan at a time. config: a YAML file in sp_odom's format "
                       "(configs/stickypillars.yaml; None: the built-in defaults); weights: overrides the config's "
                       "stickypillars.weights; frame_skip: the frame delta between the scans given (sp_odom --skip); "
                       "map_leaf: the voxel side (m) of the map kept for map().")
      .def(py::init<const py::object&, const py::object&, long, double>(), py::arg("config") = py::none(),
           py::arg("weights") = py::none(), py::arg("frame_skip") = 1, py::arg("map_leaf") = 0.2)
      .def("register_frame", &Odometry::register_frame, py::arg("points"),
           "The pose of the next scan ((N, 4) x y z reflectance or (N, 3) float32 array): the 4x4 float64 "
           "T_w_curr, the scan's LiDAR frame in the first scan's.")
      .def_property_readonly("poses", &Odometry::poses, "(K, 4, 4) float64: every pose returned so far")
      .def_property_readonly("frames", &Odometry::frames, "the number of scans registered")
      .def("map", &Odometry::map,
           "(M, 4) float32 x y z reflectance: the mapped points of the run so far, in the first scan's frame, "
           "one a map_leaf voxel");

  m.def("match", &match, py::arg("a"), py::arg("b"), py::arg("weights") = py::none(), py::arg("config") = py::none(),
        py::arg("elevation_correction") = sp::kKittiElevationCorrectionDeg,
        "StickyPillars on two scans, as sp_match: a dict with status ('ok' when T_a_b holds a pose), matches, "
        "inliers, T_a_b (4x4 float64, maps b's points into a's frame), inlier_rmse, keypoints_a, keypoints_b. "
        "weights: a safetensors file (None: the shipped weights); config: a matcher YAML (configs/matcher.yaml); "
        "elevation_correction: degrees every point is raised by first (KITTI's artefact, as sp_match and the "
        "odometry correct it; 0: the points as given).");
}
