// Reliability, end to end through sp_odom: interruption (SIGINT / SIGTERM flush and exit 130 / 143,
// SIGKILL leaves a valid prefix), byte-identical reruns, degenerate scans with every front-end, and clear
// errors for mismatched weights and configs. Every case runs the real binary on a small simulated sequence.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/pose.hpp"
#include "data/kitti_io.hpp"
#include "matcher/model.hpp"
#include "matcher/safetensors.hpp"
#include "process_helpers.hpp"
#include "sim_helpers.hpp"

namespace {

namespace fs = std::filesystem;

struct RunResult {
  int code = -1;
  std::string output;  // stdout and stderr together
};

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

RunResult run_odom(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string(SP_ODOM_BIN) + " " + args + " --quiet > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(log)};
}

std::vector<std::string> lines_of(const fs::path& path) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// A devkit pose line: exactly 12 finite numbers. Returns false for a torn or malformed line.
bool parse_pose_line(const std::string& line, sp::Pose* T) {
  std::istringstream ss(line);
  std::array<double, 12> v{};
  for (double& x : v)
    if (!(ss >> x) || !std::isfinite(x)) return false;
  std::string rest;
  if (ss >> rest) return false;
  if (T) *T = sp::pose_from_row_major(v);
  return true;
}

struct PoseFile {
  std::vector<sp::Pose> poses;
  std::size_t bad_lines = 0, non_rigid = 0;
  bool ends_with_newline = true;
};

PoseFile read_pose_file(const fs::path& path) {
  PoseFile f;
  const std::string text = read_text(path);
  f.ends_with_newline = text.empty() || text.back() == '\n';
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    sp::Pose T;
    if (!parse_pose_line(line, &T)) {
      ++f.bad_lines;
      continue;
    }
    if (!sp::is_rigid(T.linear())) ++f.non_rigid;
    f.poses.push_back(T);
  }
  return f;
}

class Reliability : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("sp_reliability_" + std::to_string(::getpid()));
    sp::test::simulate_short_sequence(root_, "07", "urban", kSimFrames);
    // A random-weight model of the default architecture: the StickyPillars front-end runs (its matches are
    // meaningless, so it exercises the refusal and fallback paths) without trained weights.
    weights_ = root_ / "random.safetensors";
    sp::write_safetensors(weights_.string(), sp::random_model(sp::ModelDims{}, 7));
  }
  // SP_KEEP_TEST_DATA=1 keeps the sequences and every run's output for inspection.
  static void TearDownTestSuite() {
    if (std::getenv("SP_KEEP_TEST_DATA") == nullptr) fs::remove_all(root_);
    else std::printf("kept %s\n", root_.c_str());
  }

  static fs::path seq_dir(const std::string& id) { return root_ / "sequences" / id; }
  static sp::PointCloud sim_scan(std::size_t i) {
    return sp::read_velodyne_bin((seq_dir("07") / "velodyne" / sp::frame_file_name(i)).string());
  }
  static std::string frontend_args(const std::string& frontend) {
    return "--frontend " + frontend + (frontend == "stickypillars" ? " --weights " + weights_.string() : "");
  }

  // Writes sequence `id` (scans, times at 10 Hz, the simulated calibration) under the suite's root.
  static void write_sequence(const std::string& id, const std::vector<sp::PointCloud>& scans) {
    const fs::path dir = seq_dir(id);
    fs::remove_all(dir);
    fs::create_directories(dir / "velodyne");
    std::vector<double> times;
    for (std::size_t i = 0; i < scans.size(); ++i) {
      sp::write_velodyne_bin((dir / "velodyne" / sp::frame_file_name(i)).string(), scans[i]);
      times.push_back(0.1 * double(i));
    }
    sp::write_times((dir / "times.txt").string(), times);
    fs::copy_file(seq_dir("07") / "calib.txt", dir / "calib.txt");
  }

  static constexpr std::size_t kSimFrames = 30;
  static fs::path root_, weights_;
};
fs::path Reliability::root_, Reliability::weights_;

// ---------------------------------------------------------------------------------------------- interruption

struct Interrupted {
  int status = 0;
  std::string output;
  PoseFile poses;
  std::vector<std::string> frames;
};

// Starts sp_odom on the 30-frame sequence, sends `sig` once `after` frames are on disk, waits for it.
Interrupted interrupt_run(const fs::path& root, const fs::path& out, int sig, std::size_t after) {
  fs::create_directories(out);
  const fs::path log = out / "log.txt";
  const pid_t pid = sp::test::spawn_logged(
      {SP_ODOM_BIN, "--kitti-root", root.string(), "--seq", "07", "--frontend", "loam", "--output", out.string(), "--quiet"},
      log.string());
  Interrupted r;
  // Poll (a guard of at most 120 s, not a timing assertion) until `after` frames are written.
  bool exited = false;
  for (int i = 0; i < 12000 && !exited; ++i) {
    if (lines_of(out / "07_frames.txt").size() >= after) break;
    exited = ::waitpid(pid, &r.status, WNOHANG) == pid;
    ::usleep(10000);
  }
  EXPECT_FALSE(exited) << "sp_odom ended before it could be interrupted: " << read_text(log);
  if (!exited) {
    ::kill(pid, sig);
    ::waitpid(pid, &r.status, 0);
  }
  r.output = read_text(log);
  r.poses = read_pose_file(out / "07.txt");
  r.frames = lines_of(out / "07_frames.txt");
  return r;
}

TEST_F(Reliability, SigintAndSigtermFlushTheWrittenPosesAndExitNonZero) {
  for (const int sig : {SIGINT, SIGTERM}) {
    const Interrupted r = interrupt_run(root_, root_ / ("int_" + std::to_string(sig)), sig, 3);
    ASSERT_TRUE(WIFEXITED(r.status)) << "killed instead of exiting cleanly";
    EXPECT_EQ(WEXITSTATUS(r.status), 128 + sig);
    const std::string name = sig == SIGINT ? "SIGINT" : "SIGTERM";
    const auto at = r.output.find("interrupted by " + name + " after ");
    ASSERT_NE(at, std::string::npos) << r.output;
    const std::size_t reported = std::stoul(r.output.substr(at + name.size() + 22));
    EXPECT_GE(reported, 3u);
    EXPECT_LT(reported, kSimFrames);
    // Every line complete and rigid, one frame index per pose line, as many as the message says.
    EXPECT_EQ(r.poses.bad_lines, 0u);
    EXPECT_EQ(r.poses.non_rigid, 0u);
    EXPECT_TRUE(r.poses.ends_with_newline);
    EXPECT_EQ(r.poses.poses.size(), reported);
    EXPECT_EQ(r.frames.size(), reported);
    for (std::size_t k = 0; k < r.frames.size(); ++k) EXPECT_EQ(r.frames[k], std::to_string(k));
  }
}

TEST_F(Reliability, SigkillLeavesAValidPrefix) {
  const Interrupted r = interrupt_run(root_, root_ / "kill", SIGKILL, 4);
  ASSERT_TRUE(WIFSIGNALED(r.status));
  EXPECT_EQ(WTERMSIG(r.status), SIGKILL);
  EXPECT_EQ(r.poses.bad_lines, 0u);
  EXPECT_EQ(r.poses.non_rigid, 0u);
  EXPECT_TRUE(r.poses.ends_with_newline);
  EXPECT_GE(r.poses.poses.size(), 4u);
  EXPECT_LT(r.poses.poses.size(), kSimFrames);
  // The pose line is written before its frame index: killed between the two, the index file is one short.
  EXPECT_GE(r.frames.size() + 1, r.poses.poses.size());
  EXPECT_LE(r.frames.size(), r.poses.poses.size());
}

// ----------------------------------------------------------------------------------------------- determinism

TEST_F(Reliability, RerunsGiveByteIdenticalPoseFiles) {
  for (const std::string frontend : {"loam", "cv", "stickypillars"}) {
    std::string first;
    for (int run = 0; run < 2; ++run) {
      const fs::path out = root_ / ("det_" + frontend + std::to_string(run));
      const RunResult r = run_odom("--kitti-root " + root_.string() + " --seq 07 --last 7 " + frontend_args(frontend) +
                                       " --output " + out.string(),
                                   root_ / ("det_" + frontend + ".log"));
      ASSERT_EQ(r.code, 0) << r.output;
      const std::string poses = read_text(out / "07.txt");
      EXPECT_EQ(read_pose_file(out / "07.txt").poses.size(), 8u);
      if (run == 0)
        first = poses;
      else
        EXPECT_EQ(poses, first) << frontend << ": the rerun differs";
    }
  }
}

// -------------------------------------------------------------------------------------------- degenerate data

struct CaseOutcome {
  PoseFile poses;
  nlohmann::json summary;
};

// Runs every front-end on sequence `id`, checks the common contract (exit 0, one rigid finite pose per
// frame) and prints one table row each (the table of docs/reliability.md is made of them).
std::vector<CaseOutcome> run_every_frontend(const fs::path& root, const std::string& id, std::size_t frames,
                                            const std::string& label, const std::string& weights) {
  std::vector<CaseOutcome> outcomes;
  for (const std::string frontend : {"loam", "cv", "stickypillars"}) {
    const fs::path out = root / ("out_" + id + "_" + frontend);
    const std::string fe =
        "--frontend " + frontend + (frontend == "stickypillars" ? " --weights " + weights : std::string());
    const RunResult r = run_odom("--kitti-root " + root.string() + " --seq " + id + " " + fe + " --output " +
                                     out.string(),
                                 root / ("log_" + id + "_" + frontend + ".txt"));
    EXPECT_EQ(r.code, 0) << label << " / " << frontend << ":\n" << r.output;
    CaseOutcome c;
    c.poses = read_pose_file(out / (id + ".txt"));
    EXPECT_EQ(c.poses.poses.size(), frames) << label << " / " << frontend;
    EXPECT_EQ(c.poses.bad_lines, 0u) << label << " / " << frontend << ": NaN or malformed pose line";
    EXPECT_EQ(c.poses.non_rigid, 0u) << label << " / " << frontend;
    if (fs::exists(out / (id + "_summary.json"))) c.summary = nlohmann::json::parse(read_text(out / (id + "_summary.json")));
    const double travel = c.poses.poses.empty() ? 0 : c.poses.poses.back().translation().norm();
    std::printf("RELIABILITY | %s | %s | %zu | %d | %d | %d | %d | %d | %d | %.3f |\n", label.c_str(),
                frontend.c_str(), c.poses.poses.size(), c.summary.value("degenerate_frames", -1),
                c.summary.value("warnings", -1), c.summary.value("fallbacks", -1),
                c.summary.value("geometry_degenerate_frames", -1), c.summary.value("poor_fit_frames", -1),
                c.summary.value("dropped_non_finite_points", -1), travel);
    outcomes.push_back(c);
  }
  return outcomes;
}

// Simulated frames 0..6 with frame 3 replaced: the car keeps moving while the scan is unusable.
std::vector<sp::PointCloud> with_frame3(const sp::PointCloud& replacement, const std::vector<sp::PointCloud>& sim) {
  std::vector<sp::PointCloud> scans(sim.begin(), sim.begin() + 7);
  scans[3] = replacement;
  return scans;
}

TEST_F(Reliability, DegenerateScansKeepThePredictedPoseAndAreCounted) {
  std::vector<sp::PointCloud> sim;
  for (std::size_t i = 0; i < 7; ++i) sim.push_back(sim_scan(i));
  struct Case {
    std::string id, label;
    sp::PointCloud scan;
  };
  sp::PointCloud ten(sim[3].begin(), sim[3].begin() + 10);
  sp::PointCloud identical(2000, sp::PointXYZI{8.f, 1.f, -1.2f, 0.3f});
  const std::vector<Case> cases = {{"e0", "empty scan", {}}, {"e1", "10 points", ten},
                                   {"e2", "2000 identical points", identical}};
  for (const Case& c : cases) {
    write_sequence(c.id, with_frame3(c.scan, sim));
    const auto outcomes = run_every_frontend(root_, c.id, 7, c.label, weights_.string());
    for (const CaseOutcome& o : outcomes) {
      EXPECT_EQ(o.summary.value("degenerate_frames", -1), 1) << c.label;
      EXPECT_GE(o.summary.value("warnings", -1), 1) << c.label;
      // The predicted pose bridges the gap: the car still drives forward (camera z) through frame 3.
      ASSERT_EQ(o.poses.poses.size(), 7u);
      EXPECT_GT(o.poses.poses[4].translation().z(), o.poses.poses[2].translation().z()) << c.label;
    }
  }
}

TEST_F(Reliability, NonFinitePointsAreDroppedAndCounted) {
  std::vector<sp::PointCloud> sim;
  for (std::size_t i = 0; i < 7; ++i) sim.push_back(sim_scan(i));
  // Frame 3: every 10th point has a NaN, +Inf or -Inf coordinate; frame 4: nothing but NaN (an empty scan).
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  std::size_t poisoned = 0;
  for (std::size_t i = 0; i < sim[3].size(); i += 10, ++poisoned) {
    if (poisoned % 3 == 0) sim[3][i].x = nan;
    if (poisoned % 3 == 1) sim[3][i].y = inf;
    if (poisoned % 3 == 2) sim[3][i].z = -inf;
  }
  const std::size_t all_nan = sim[4].size();
  for (auto& p : sim[4]) p.x = p.y = p.z = nan;
  write_sequence("e3", sim);
  const auto outcomes = run_every_frontend(root_, "e3", 7, "NaN / Inf coordinates", weights_.string());
  for (const CaseOutcome& o : outcomes) {
    EXPECT_EQ(o.summary.value("dropped_non_finite_points", std::size_t(0)), poisoned + all_nan);
    EXPECT_EQ(o.summary.value("degenerate_frames", -1), 1);  // the all-NaN frame
  }
}

TEST_F(Reliability, AbsurdFiniteCoordinatesDoNotPoisonThePoses) {
  // Finite but absurd points (corrupt files): every 50th point of frames 3 and 4 moved to +-1e30 m or to
  // the largest float. They pass the reader (finite) and must not overflow voxel keys, curvatures or solves.
  std::vector<sp::PointCloud> sim;
  for (std::size_t i = 0; i < 7; ++i) sim.push_back(sim_scan(i));
  const float big[] = {1e30f, -1e30f, std::numeric_limits<float>::max(), -std::numeric_limits<float>::max()};
  for (std::size_t f : {3u, 4u})
    for (std::size_t i = 0, k = 0; i < sim[f].size(); i += 50, ++k) {
      sim[f][i].x = big[k % 4];
      sim[f][i].z = big[(k + 1) % 4];
    }
  write_sequence("e7", sim);
  const auto outcomes = run_every_frontend(root_, "e7", 7, "every 50th point at 1e30 m / FLT_MAX", weights_.string());
  for (const CaseOutcome& o : outcomes) {
    ASSERT_EQ(o.poses.poses.size(), 7u);
    // The car drove about 2 m in these 7 frames (the other cases): the far points must not throw it off.
    EXPECT_LT(o.poses.poses.back().translation().norm(), 5.0);
    EXPECT_GT(o.poses.poses.back().translation().norm(), 1.0);
  }
}

TEST_F(Reliability, StandstillStaysPut) {
  // 100 frames of the first simulated scan, each with fresh 2 cm sensor noise (the simulator's range noise).
  const sp::PointCloud base = sim_scan(0);
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.f, 0.02f);
  std::vector<sp::PointCloud> scans(100, base);
  for (auto& scan : scans)
    for (auto& p : scan) {
      p.x += noise(rng);
      p.y += noise(rng);
      p.z += noise(rng);
    }
  write_sequence("e4", scans);
  const auto outcomes = run_every_frontend(root_, "e4", 100, "100-frame standstill", weights_.string());
  for (const CaseOutcome& o : outcomes) {
    ASSERT_EQ(o.poses.poses.size(), 100u);
    // Measured: 3.5-6.3 cm after 100 frames with 2 cm isotropic noise on every coordinate.
    EXPECT_LT(o.poses.poses.back().translation().norm(), 0.10);
    EXPECT_LT(sp::rotation_angle(o.poses.poses.back().linear()) * 180 / M_PI, 0.5);
    EXPECT_EQ(o.summary.value("degenerate_frames", -1), 0);
    // The scan-to-map checks stay quiet on a well-observed scene.
    EXPECT_EQ(o.summary.value("geometry_degenerate_frames", -1), 0);
    EXPECT_EQ(o.summary.value("poor_fit_frames", -1), 0);
  }
}

TEST_F(Reliability, SuddenLargeYawGivesRigidPoses) {
  // From frame 3 on the sensor is turned by 90 deg about its vertical axis: an impossible jump for a car
  // at 10 Hz; every front-end must still return rigid finite poses (tracking it is not required) and the
  // jump must not pass silently: the scan fits the map poorly (a third of the usual matched fraction).
  std::vector<sp::PointCloud> scans;
  const Eigen::Matrix3f R = Eigen::AngleAxisf(float(-M_PI / 2), Eigen::Vector3f::UnitZ()).toRotationMatrix();
  for (std::size_t i = 0; i < 8; ++i) {
    sp::PointCloud s = sim_scan(i);
    if (i >= 3)
      for (auto& p : s) {
        const Eigen::Vector3f q = R * p.xyz();
        p.x = q.x(), p.y = q.y(), p.z = q.z();
      }
    scans.push_back(s);
  }
  write_sequence("e5", scans);
  const auto outcomes = run_every_frontend(root_, "e5", 8, "90 deg yaw between frames 2 and 3", weights_.string());
  for (const CaseOutcome& o : outcomes) {
    ASSERT_EQ(o.poses.poses.size(), 8u);
    // Camera frame: yaw is about the camera's y axis (KITTI camera: x right, y down, z forward).
    const Eigen::Matrix3d dR = o.poses.poses[2].linear().transpose() * o.poses.poses[3].linear();
    std::printf("RELIABILITY-YAW | %s | estimated turn at frame 3: %.1f deg\n", o.summary.value("frontend", "?").c_str(),
                sp::rotation_angle(dR) * 180 / M_PI);
    EXPECT_GE(o.summary.value("poor_fit_frames", -1), 1);
    EXPECT_GE(o.summary.value("warnings", -1), 1);
  }
}

TEST_F(Reliability, FeaturelessTunnelGivesRigidPoses) {
  // A straight 10 m wide, 6 m high concrete tunnel, 700 m long, driven at 10 m/s for 20 frames: every scan
  // looks the same along the axis, so no LiDAR odometry can observe the forward motion. Required: no crash,
  // rigid finite poses, and the unobservable axis flagged (the scan-to-map observability test); what each
  // front-end makes of it is printed (docs/reliability.md).
  sp::SimulatorConfig cfg = sp::load_simulator_config("", "urban");
  sp::MeshSet m;
  const float L0 = -100, L1 = 600, W = 5, H = 6;
  m.add_quad(sp::Material::asphalt, {L0, -W, 0}, {L1, -W, 0}, {L1, W, 0}, {L0, W, 0}, 0.3f);
  m.add_quad(sp::Material::concrete, {L0, -W, 0}, {L1, -W, 0}, {L1, -W, H}, {L0, -W, H}, 0.5f);
  m.add_quad(sp::Material::concrete, {L0, W, 0}, {L1, W, 0}, {L1, W, H}, {L0, W, H}, 0.5f);
  m.add_quad(sp::Material::concrete, {L0, -W, H}, {L1, -W, H}, {L1, W, H}, {L0, W, H}, 0.5f);
  std::vector<sp::Pose> T(20, sp::Pose::Identity());
  for (std::size_t i = 0; i < T.size(); ++i) T[i].translation() = Eigen::Vector3d(double(i), 0, cfg.sensor.mount_height);
  sp::World world;
  world.static_meshes = std::move(m);
  sp::ScanSimulator sim(cfg, sp::route_from_lidar_poses(T, cfg.sensor), std::move(world));
  std::vector<sp::PointCloud> scans;
  for (std::size_t i = 0; i < T.size(); ++i) scans.push_back(sim.render(i));
  write_sequence("e6", scans);
  const auto outcomes = run_every_frontend(root_, "e6", 20, "featureless tunnel, 19 m driven", weights_.string());
  for (const CaseOutcome& o : outcomes) {
    ASSERT_EQ(o.poses.poses.size(), 20u);
    // Sideways (camera x) and vertical (camera y) motion stay observable: walls, floor and ceiling.
    EXPECT_LT(std::abs(o.poses.poses.back().translation().x()), 0.5);
    EXPECT_LT(std::abs(o.poses.poses.back().translation().y()), 0.5);
    // Measured: all 19 mapped scans of every front-end (observability 0.010-0.018 against >= 0.085 on
    // simulated sequence 07).
    EXPECT_GE(o.summary.value("geometry_degenerate_frames", -1), 15);
    EXPECT_GE(o.summary.value("warnings", -1), 15);
  }
}

// ------------------------------------------------------------------------------------------------ mismatches

class Mismatch : public Reliability {
 protected:
  RunResult run_with(const std::string& extra) {
    return run_odom("--kitti-root " + root_.string() + " --seq 07 --last 1 --output " + (root_ / "mm").string() +
                        " " + extra,
                    root_ / "mm.log");
  }
  fs::path write_config(const std::string& name, const std::string& yaml) {
    const fs::path p = root_ / name;
    std::ofstream(p) << yaml;
    return p;
  }
  fs::path write_weights(const std::string& name, const sp::SafeTensors& st) {
    const fs::path p = root_ / name;
    sp::write_safetensors(p.string(), st);
    return p;
  }
};

TEST_F(Mismatch, ConfigKeyThatDoesNotExistIsNamed) {
  const RunResult r = run_with("--frontend loam --config " +
                               write_config("typo.yaml", "mapping:\n  plane_lef: 0.8\n").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("plane_lef"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("typo.yaml"), std::string::npos) << r.output;
}

TEST_F(Mismatch, OutOfRangeValuesAreNamed) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"mapping:\n  line_leaf: -0.4\n", "line_leaf"},
      {"features:\n  less_flat_leaf: -0.2\n", "less_flat_leaf"},
      {"stickypillars:\n  matcher:\n    keypoints:\n      count: 0\n", "count"},
      {"mapping:\n  rounds: 0\n", "rounds"}};
  for (const auto& [yaml, key] : cases) {
    const RunResult r = run_with("--frontend stickypillars --weights " + weights_.string() + " --config " +
                                 write_config("range.yaml", yaml).string());
    EXPECT_NE(r.code, 0) << yaml;
    EXPECT_NE(r.output.find(key), std::string::npos) << yaml << r.output;
    EXPECT_FALSE(fs::exists(root_ / "mm" / "07.txt")) << "no output before the config is accepted";
  }
}

TEST_F(Mismatch, WeightsOfAnotherArchitectureNameTheTensor) {
  const sp::SafeTensors good = sp::random_model(sp::ModelDims{}, 3);
  const std::string victim = "graph.3.value.weight";  // a 32 x 32 matrix of the default model
  ASSERT_EQ(good.tensors.count(victim), 1u);

  sp::SafeTensors missing = good;
  missing.tensors.erase(victim);
  RunResult r = run_with("--frontend stickypillars --weights " + write_weights("missing.safetensors", missing).string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find(victim), std::string::npos) << r.output;

  sp::SafeTensors renamed = good;
  renamed.tensors["renamed." + victim] = renamed.tensors.at(victim);
  renamed.tensors.erase(victim);
  r = run_with("--frontend stickypillars --weights " + write_weights("renamed.safetensors", renamed).string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find(victim), std::string::npos) << r.output;

  // Metadata of a wider model (feature_dim 64) over the tensors of the default one (32).
  sp::SafeTensors wider = good;
  sp::ModelDims dims;
  dims.feature_dim = 64;
  for (const auto& [key, value] : dims.to_metadata()) wider.metadata[key] = value;
  r = run_with("--frontend stickypillars --weights " + write_weights("wider.safetensors", wider).string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("shape"), std::string::npos) << r.output;

  // A tensor whose shape differs from what the metadata implies.
  sp::SafeTensors reshaped = good;
  sp::Tensor& t = reshaped.tensors.at(victim);
  t.shape.push_back(1);
  r = run_with("--frontend stickypillars --weights " + write_weights("reshaped.safetensors", reshaped).string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find(victim), std::string::npos) << r.output;
}

}  // namespace
