// _spcore: the C++ pipeline seen from Python, so that training uses exactly the key-points, pillars and
// ground truth that inference uses (no second implementation in Python). Arrays cross as numpy float32
// (points, key-points, pillars) and float64 (poses); key-points are (n, 3), pillars (n, D) row-major, which
// is the memory layout of the C++ D x n column-major matrix.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <random>

#include "common/config.hpp"
#include "common/error.hpp"
#include "data/elevation_correction.hpp"
#include "data/kitti_io.hpp"
#include "data/sequence.hpp"
#include "matcher/analysis/ground_truth.hpp"
#include "matcher/keypoint_selector.hpp"
#include "matcher/keypoints.hpp"
#include "matcher/model.hpp"
#include "matcher/pillars.hpp"
#include "matcher/rigid_fit.hpp"
#include "matcher/sinkhorn.hpp"
#include "matcher/stickypillars.hpp"
#include "training/augment.hpp"

namespace py = pybind11;
using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Points = py::array_t<float, py::array::c_style | py::array::forcecast>;

namespace sp {
namespace {

PointCloud cloud_from_numpy(const Points& a) {
  if (a.ndim() != 2 || (a.shape(1) != 4 && a.shape(1) != 3))
    throw Error("points must be an (N, 4) or (N, 3) float array, got ndim " + std::to_string(a.ndim()));
  const auto v = a.unchecked<2>();
  PointCloud c(std::size_t(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    c[std::size_t(i)] = {v(i, 0), v(i, 1), v(i, 2), a.shape(1) == 4 ? v(i, 3) : 0.f};
  return c;
}

py::array_t<float> cloud_to_numpy(const PointCloud& c) {
  py::array_t<float> out({py::ssize_t(c.size()), py::ssize_t(4)});
  auto v = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < c.size(); ++i)
    v(py::ssize_t(i), 0) = c[i].x, v(py::ssize_t(i), 1) = c[i].y, v(py::ssize_t(i), 2) = c[i].z,
                  v(py::ssize_t(i), 3) = c[i].intensity;
  return out;
}

Eigen::Matrix3Xf keypoints_from_numpy(const RowMatrixXf& kp) {
  if (kp.cols() != 3) throw Error("key-points must be an (n, 3) array, got " + std::to_string(kp.cols()) + " columns");
  return kp.transpose();
}

// Training asks for the config twice a pair: a file is parsed again only when its path or time changes.
const MatcherConfig& matcher_config(const std::string& path) {
  static std::string cached_path;
  static std::filesystem::file_time_type cached_time;
  static MatcherConfig cached;
  static bool valid = false;
  std::error_code ec;
  const auto time = path.empty() ? std::filesystem::file_time_type{} : std::filesystem::last_write_time(path, ec);
  if (!valid || path != cached_path || ec || time != cached_time) {
    valid = false;  // stays invalid when loading throws
    cached = path.empty() ? MatcherConfig{} : load_config<MatcherConfig>(path);
    cached_path = path, cached_time = time, valid = !ec;
  }
  return cached;
}

// Features of one frame (Sec. 3.1) under a training augmentation (training/augment.hpp).
py::dict describe(const Points& points, const Eigen::Matrix3d& rotation, double dropout, double jitter,
                  unsigned seed, int points_per_pillar, const std::string& config) {
  const MatcherConfig& cfg = matcher_config(config);
  AugmentedFeatures f =
      augmented_features(cloud_from_numpy(points), {rotation, dropout, jitter, seed}, points_per_pillar, cfg);
  py::dict d;
  d["keypoints"] = RowMatrixXf(f.keypoints.xyz.transpose());
  d["pillars"] = RowMatrixXf(Eigen::Map<const RowMatrixXf>(f.pillars.data(), f.pillars.cols(), f.pillars.rows()));
  d["sharp"] = std::vector<bool>(f.keypoints.sharp.begin(), f.keypoints.sharp.end());
  d["usable_points"] = f.keypoints.usable_points;
  return d;
}

py::dict label(const RowMatrixXf& kp_a, const RowMatrixXf& kp_b, const Eigen::Matrix4d& T_a_b, double match_distance,
               double unmatched_distance) {
  const GroundTruth gt = label_ground_truth(keypoints_from_numpy(kp_a), keypoints_from_numpy(kp_b), Pose(T_a_b),
                                            {match_distance, unmatched_distance});
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> matches(Eigen::Index(gt.matches.size()), 2);
  for (std::size_t k = 0; k < gt.matches.size(); ++k) matches.row(Eigen::Index(k)) = gt.matches[k].transpose();
  py::dict d;
  d["matches"] = matches;
  d["unmatched_a"] = gt.unmatched_a;
  d["unmatched_b"] = gt.unmatched_b;
  d["ignored_a"] = gt.ignored_a;
  d["ignored_b"] = gt.ignored_b;
  return d;
}

// The C++ forward pass + Sinkhorn: log P, (n+1) x (m+1) with the dustbins last (for the parity test).
RowMatrixXf log_assignment(const std::string& weights, const RowMatrixXf& kp_a, const RowMatrixXf& pillars_a,
                           const RowMatrixXf& kp_b, const RowMatrixXf& pillars_b, int iterations, bool log_domain) {
  const StickyPillarsNet net = StickyPillarsNet::from_file(weights);
  Eigen::MatrixXf scores, log_p;
  net.scores(keypoints_from_numpy(kp_a), pillars_a.transpose(), keypoints_from_numpy(kp_b), pillars_b.transpose(),
             scores);
  SinkhornConfig sc;
  sc.iterations = iterations;
  sc.tolerance = 0;  // exactly `iterations`, as the PyTorch twin runs them
  sc.force_log_domain = log_domain;
  Sinkhorn(sc).solve(scores, net.bin_score(), log_p);
  return log_p;
}

py::dict pose_to_dict(const RobustPose& p) {
  py::dict d;
  d["status"] = to_string(p.status);
  d["T_a_b"] = Eigen::Matrix4d(p.T_a_b.matrix());
  d["inliers"] = p.inliers;
  d["rmse"] = p.rmse;
  d["overlap"] = p.overlap;
  return d;
}

py::dict robust_pose_py(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b, const Eigen::VectorXd& w,
                        const std::string& config) {
  return pose_to_dict(robust_pose(a, b, w, matcher_config(config).pose));
}

// The matcher's pose from one assignment (StickyPillars pose_from_assignment): mutual matches of log P at
// matching.min_confidence (min_confidence >= 0 overrides it), then pose.estimator of the config.
py::dict pose_from_log_p(const RowMatrixXf& kp_a, const RowMatrixXf& kp_b, const RowMatrixXf& log_p,
                         double min_confidence, const std::string& config) {
  MatcherConfig cfg = matcher_config(config);
  if (min_confidence >= 0) cfg.matching.min_confidence = min_confidence;
  validate_pose_config(cfg.pose);
  const Eigen::MatrixXf lp = log_p;
  const std::vector<Match> matches = extract_matches(lp, cfg.matching);
  return pose_to_dict(
      pose_from_assignment(keypoints_from_numpy(kp_a), keypoints_from_numpy(kp_b), lp, matches, cfg.pose));
}

py::dict match_result_to_dict(const MatchResult& r) {
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> idx(Eigen::Index(r.matches.size()), 2);
  std::vector<float> conf;
  for (std::size_t k = 0; k < r.matches.size(); ++k) {
    idx(Eigen::Index(k), 0) = r.matches[k].a, idx(Eigen::Index(k), 1) = r.matches[k].b;
    conf.push_back(r.matches[k].confidence);
  }
  py::dict d;
  d["status"] = to_string(r.status);
  d["T_a_b"] = Eigen::Matrix4d(r.T_a_b.matrix());
  d["matches"] = idx;
  d["confidence"] = conf;
  d["inliers"] = r.inliers;
  d["overlap"] = r.overlap;
  d["ground_applied"] = r.ground_applied;
  d["ground_cells"] = r.ground_cells;
  d["keypoints_a"] = RowMatrixXf(r.keypoints_a.xyz.transpose());
  d["keypoints_b"] = RowMatrixXf(r.keypoints_b.xyz.transpose());
  d["keypoint_index_a"] = r.keypoints_a.index;  // -1: a constructed (structure) key-point
  d["keypoint_index_b"] = r.keypoints_b.index;
  d["network_ms"] = r.timings.network;
  d["sinkhorn_ms"] = r.timings.sinkhorn;
  return d;
}

// The C++ defaults of every parameter the Python side also names, so that a test can check that both agree
// (training/tests/test_defaults.py).
py::dict defaults() {
  const ModelDims md;
  const MatcherConfig mc;
  const GroundTruthConfig gt;
  py::dict model;
  model["points_per_pillar"] = md.points_per_pillar;
  model["point_features"] = md.point_features;
  model["feature_dim"] = md.feature_dim;
  model["positional_widths"] = md.positional_widths;
  model["layers"] = md.layers;
  model["heads"] = md.heads;
  model["bn_eps"] = md.bn_eps;
  model["position_scale"] = md.position_scale;
  model["message_mlp"] = md.message_mlp;
  model["pointnet_pillars"] = md.pointnet_pillars;
  py::dict d;
  d["model"] = model;
  d["match_distance"] = gt.match_distance;
  d["unmatched_distance"] = gt.unmatched_distance;
  d["min_confidence"] = mc.matching.min_confidence;
  d["keypoints"] = mc.keypoints.count;
  d["sinkhorn_iterations"] = mc.sinkhorn.iterations;
  return d;
}

}  // namespace
}  // namespace sp

PYBIND11_MODULE(_spcore, m) {
  using namespace sp;
  m.doc() = "StickyPillars C++ core for training (key-points, pillars, ground truth, forward pass)";
  py::register_exception<Error>(m, "Error", PyExc_ValueError);

  py::class_<KittiSequence>(m, "Sequence")
      // Training labels and pair errors want the exact trajectory (truth/NN.txt where a simulated
      // reference has errors); exact=False reads the reference of poses/NN.txt.
      .def(py::init([](const std::string& root, const std::string& id, bool exact) {
             return KittiSequence(root, id, BinFormat::xyzi, exact ? PoseSource::exact : PoseSource::reference);
           }),
           py::arg("root"), py::arg("id"), py::arg("exact") = true)
      .def("__len__", &KittiSequence::size)
      .def("has_ground_truth", &KittiSequence::has_ground_truth)
      .def("cloud", [](const KittiSequence& s, std::size_t i) { return cloud_to_numpy(s.cloud(i)); })
      .def("gt_lidar", [](const KittiSequence& s, std::size_t i) { return Eigen::Matrix4d(s.gt_lidar(i).matrix()); });

  m.def("read_bin", [](const std::string& path) { return cloud_to_numpy(read_velodyne_bin(path)); }, py::arg("path"));
  m.attr("KITTI_ELEVATION_CORRECTION_DEG") = kKittiElevationCorrectionDeg;
  m.def("correct_elevation", [](const Points& points, double degrees) {
    PointCloud c = cloud_from_numpy(points);
    correct_elevation(c, degrees);
    return cloud_to_numpy(c);
  }, py::arg("points"), py::arg("degrees") = kKittiElevationCorrectionDeg,
        "(N, 4) points raised by `degrees` (data/elevation_correction.hpp; KITTI's artefact, as sp_odom corrects it)");
  // The devkit files through the C++ parsers (rigidity and line checks included), not a second parser.
  m.def("read_poses", [](const std::string& path) {
    std::vector<Eigen::Matrix4d> out;
    for (const Pose& P : read_poses(path)) out.push_back(P.matrix());
    return out;
  }, py::arg("path"), "KITTI pose file -> list of 4x4 (camera frame, as stored)");
  m.def("read_calib_tr", [](const std::string& path) { return Eigen::Matrix4d(read_calib(path).Tr.matrix()); },
        py::arg("path"), "Tr (LiDAR -> camera 0) of a KITTI calib.txt, 4x4");
  m.def("describe", &describe, py::arg("points"), py::arg("rotation") = Eigen::Matrix3d::Identity(),
        py::arg("dropout") = 0.0, py::arg("jitter") = 0.0, py::arg("seed") = 0u, py::arg("points_per_pillar") = ModelDims{}.points_per_pillar,
        py::arg("config") = "",
        "Key-points (n, 3) and pillars (n, z*11) of a scan; dropout/jitter before selection, rotation after.");
  m.def("label", &label, py::arg("kp_a"), py::arg("kp_b"), py::arg("T_a_b"),
        py::arg("match_distance") = GroundTruthConfig{}.match_distance,
        py::arg("unmatched_distance") = GroundTruthConfig{}.unmatched_distance);
  m.def("defaults", &defaults, "C++ defaults of the parameters that training also names");
  m.def("keypoint_selector", [](const std::string& config) { return effective_selector(matcher_config(config).keypoints); },
        py::arg("config") = "", "the key-point selector describe() runs with this matcher YAML (auto: smoothness)");
  m.def("log_assignment", &log_assignment, py::arg("weights"), py::arg("kp_a"), py::arg("pillars_a"),
        py::arg("kp_b"), py::arg("pillars_b"), py::arg("iterations") = 100, py::arg("log_domain") = false);
  m.def("robust_pose", &robust_pose_py, py::arg("a"), py::arg("b"), py::arg("w"), py::arg("config") = "",
        "RANSAC + weighted Kabsch on correspondences a_k <-> b_k (3 x K each).");
  m.def("pose_from_log_p", &pose_from_log_p, py::arg("kp_a"), py::arg("kp_b"), py::arg("log_p"),
        py::arg("min_confidence") = -1.0, py::arg("config") = "",
        "The matcher's pose from log P ((n+1) x (m+1), dustbins last): mutual matches, then pose.estimator.");
  m.def("write_random_model", [](const std::string& path, int points_per_pillar, int feature_dim, int layers,
                                 int heads, unsigned seed) {
    ModelDims d;
    d.points_per_pillar = points_per_pillar, d.feature_dim = feature_dim, d.layers = layers, d.heads = heads;
    write_safetensors(path, random_model(d, seed));
  });

  py::class_<StickyPillarsMatcher>(m, "Matcher")
      .def(py::init([](const std::string& weights, const std::string& config) {
             return StickyPillarsMatcher(matcher_config(config), weights);
           }),
           py::arg("weights"), py::arg("config") = "")
      .def("match", [](StickyPillarsMatcher& sm, const Points& a, const Points& b) {
        return match_result_to_dict(sm.match(cloud_from_numpy(a), cloud_from_numpy(b)));
      });
}
