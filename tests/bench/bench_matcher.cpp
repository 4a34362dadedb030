// StickyPillars speed (Google Benchmark). Targets: inference n = m = 500 <= 20 ms a pair with
// Sinkhorn, key-points + pillars <= 10 ms a scan, both on ONE core; the second argument is the thread count.
//   build/tests/bench/bench_matcher [--benchmark_filter=Inference]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <random>

#include "data/kitti_io.hpp"
#include "matcher/ground.hpp"
#include "matcher/keypoint_selector.hpp"
#include "matcher/keypoints.hpp"
#include "matcher/pillars.hpp"
#include "matcher/stickypillars.hpp"
#include "simulator/simulator.hpp"

namespace {

// A real KITTI scan when ../shared is present (arg 0 = real), else / also a simulated one.
const sp::PointCloud& scan(int which) {
  static const sp::PointCloud sim = [] {
    sp::SimulatorConfig cfg = sp::load_simulator_config("", "urban");
    cfg.frames = 2;
    return sp::ScanSimulator::procedural(cfg)->render(1);
  }();
  static const sp::PointCloud real = [] {
    const std::string p = std::string(SP_SHARED_DIR) + "/kitti/sequences/00/velodyne/000000.bin";
    return std::filesystem::exists(p) ? sp::read_velodyne_bin(p) : sp::PointCloud{};
  }();
  return which == 0 && !real.empty() ? real : sim;
}

// Real KITTI 00 frames 0 and `frame_b` when ../shared is present, else simulated urban frames 1 and 6
// (about 4 m apart).
std::pair<sp::PointCloud, sp::PointCloud> scan_pair(int frame_b) {
  char name[16];
  std::snprintf(name, sizeof name, "%06d.bin", frame_b);
  const std::string dir = std::string(SP_SHARED_DIR) + "/kitti/sequences/00/velodyne/";
  if (std::filesystem::exists(dir + name))
    return std::make_pair(sp::read_velodyne_bin(dir + "000000.bin"), sp::read_velodyne_bin(dir + name));
  sp::SimulatorConfig cfg = sp::load_simulator_config("", "urban");
  cfg.frames = 7;
  const auto sim = sp::ScanSimulator::procedural(cfg);
  return std::make_pair(sim->render(1), sim->render(6));
}

// selector 0: the paper's (smoothness, Eq. 1), 1: structure centres, 2: structure centres with the fill
// on the ground too (keypoints.structure.fill_off_ground false, as sp_odom runs them)
sp::KeypointConfig keypoint_config(int selector) {
  sp::KeypointConfig kc;
  kc.selector = selector >= 1 ? "structure" : "smoothness";
  kc.structure.fill_off_ground = selector != 2;
  return kc;
}

sp::MatcherConfig config(int threads, int selector = 0) {
  sp::MatcherConfig cfg;
  cfg.threads = threads;
  cfg.keypoints = keypoint_config(selector);
  return cfg;
}

sp::StickyPillarsMatcher full_size_matcher(int threads, int selector = 0) {
  return sp::StickyPillarsMatcher(config(threads, selector), sp::StickyPillarsNet(sp::random_model(sp::ModelDims{}, 1)));
}

// Args: scan (0 real, 1 simulated), selector (0 smoothness, 1 structure).
void BM_Keypoints(benchmark::State& state) {
  const sp::PointCloud& c = scan(int(state.range(0)));
  const sp::KeypointConfig kc = keypoint_config(int(state.range(1)));
  for (auto _ : state) benchmark::DoNotOptimize(sp::select_keypoints(c, kc));
  state.SetLabel(std::string(state.range(0) == 0 ? "real " : "simulated ") + kc.selector +
                 (kc.structure.fill_off_ground ? "" : ", fill on the ground"));
}
BENCHMARK(BM_Keypoints)->ArgsProduct({{0, 1}, {0, 1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Pillars(benchmark::State& state) {
  const sp::PointCloud& c = scan(0);
  const sp::Keypoints kp = sp::select_keypoints(c, sp::KeypointConfig{});
  for (auto _ : state)
    benchmark::DoNotOptimize(sp::pillar_features(c, kp.xyz, 128, sp::PillarConfig{}, int(state.range(0))));
}
BENCHMARK(BM_Pillars)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Key-points + pillars of one scan (the 10 ms target). Args: scan, threads, selector.
void BM_DescribeScan(benchmark::State& state) {
  const sp::StickyPillarsMatcher m = full_size_matcher(int(state.range(1)), int(state.range(2)));
  const sp::PointCloud& c = scan(int(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(m.describe(c));
  state.SetLabel(std::string(state.range(0) == 0 ? "real " : "simulated ") + m.config().keypoints.selector);
}
BENCHMARK(BM_DescribeScan)->ArgsProduct({{0, 1}, {1, 2}, {0, 1}})->Unit(benchmark::kMillisecond)->UseRealTime();

// Network + Sinkhorn (100 iterations) for n = m = 500 (the 20 ms target).
void BM_Inference(benchmark::State& state) {
  sp::StickyPillarsNet net(sp::random_model(sp::ModelDims{}, 1));
  net.set_threads(int(state.range(0)));
  const sp::StickyPillarsMatcher m = full_size_matcher(1);
  const sp::ScanFeatures a = m.describe(scan(0)), b = m.describe(scan(1));
  sp::Sinkhorn sk(sp::SinkhornConfig{});
  Eigen::MatrixXf s, log_p;
  for (auto _ : state) {
    net.scores(a.keypoints.xyz, a.pillars, b.keypoints.xyz, b.pillars, s);
    sk.solve(s, net.bin_score(), log_p);
    benchmark::DoNotOptimize(log_p.data());
  }
}
BENCHMARK(BM_Inference)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same with the shipped weights (PointNet pillars, message MLP) on the key-points they were trained on
// (structure, 500 a scan), two real KITTI frames 0 and 1 apart when ../shared is present: the 20 ms target
// as sp_match and sp_odom run it. Arg: threads.
void BM_InferenceShipped(benchmark::State& state) {
  const std::string weights = sp::default_weights_path();
  if (weights.empty()) {
    state.SkipWithError("no models/stickypillars.safetensors");
    return;
  }
  sp::MatcherConfig cfg;
  cfg.threads = int(state.range(0));
  const sp::StickyPillarsMatcher m(cfg, weights);
  const sp::StickyPillarsNet& net = m.network();
  const std::string second = std::string(SP_SHARED_DIR) + "/kitti/sequences/00/velodyne/000001.bin";
  const sp::PointCloud scan_b = std::filesystem::exists(second) ? sp::read_velodyne_bin(second) : scan(1);
  const sp::ScanFeatures a = m.describe(scan(0)), b = m.describe(scan_b);
  sp::Sinkhorn sk(m.config().sinkhorn);
  Eigen::MatrixXf s, log_p;
  for (auto _ : state) {
    net.scores(a.keypoints.xyz, a.pillars, b.keypoints.xyz, b.pillars, s);
    sk.solve(s, net.bin_score(), log_p);
    benchmark::DoNotOptimize(log_p.data());
  }
  state.SetLabel("n = " + std::to_string(a.keypoints.xyz.cols()) + ", m = " + std::to_string(b.keypoints.xyz.cols()));
}
BENCHMARK(BM_InferenceShipped)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Network(benchmark::State& state) {
  sp::StickyPillarsNet net(sp::random_model(sp::ModelDims{}, 1));
  net.set_threads(int(state.range(0)));
  const sp::StickyPillarsMatcher m = full_size_matcher(1);
  const sp::ScanFeatures a = m.describe(scan(0)), b = m.describe(scan(1));
  Eigen::MatrixXf s;
  for (auto _ : state) net.scores(a.keypoints.xyz, a.pillars, b.keypoints.xyz, b.pillars, s);
}
BENCHMARK(BM_Network)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// 501 x 501 with dustbin, 100 iterations; arg: 0 scaling domain, 1 log domain.
void BM_Sinkhorn(benchmark::State& state) {
  std::mt19937 rng(1);
  std::normal_distribution<float> g(0.f, 2.f);
  Eigen::MatrixXf s(500, 500);
  for (Eigen::Index i = 0; i < s.size(); ++i) s.data()[i] = g(rng);
  sp::SinkhornConfig cfg;
  cfg.force_log_domain = state.range(0) == 1;
  sp::Sinkhorn sk(cfg);
  Eigen::MatrixXf log_p;
  for (auto _ : state) benchmark::DoNotOptimize(sk.solve(s, 1.f, log_p));
  state.SetLabel(state.range(0) ? "log domain" : "scaling domain");
}
BENCHMARK(BM_Sinkhorn)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// Everything: two raw scans to a pose.
void BM_MatchPair(benchmark::State& state) {
  sp::StickyPillarsMatcher m = full_size_matcher(int(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(m.match(scan(0), scan(1)));
}
BENCHMARK(BM_MatchPair)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// sp_match's whole pair as users run it: the shipped weights and default config, two raw real KITTI scans 2
// frames apart (00/000000 and 000002; two simulated scans 5 frames apart without ../shared) to a pose. The
// 40 ms target on ONE core (arg 1). Arg: threads.
void BM_MatchPairShipped(benchmark::State& state) {
  const std::string weights = sp::default_weights_path();
  if (weights.empty()) {
    state.SkipWithError("no models/stickypillars.safetensors");
    return;
  }
  static const std::pair<sp::PointCloud, sp::PointCloud> pair = scan_pair(2);
  sp::MatcherConfig cfg;
  cfg.threads = int(state.range(0));
  sp::StickyPillarsMatcher m(cfg, weights);
  sp::MatchResult r;
  for (auto _ : state) benchmark::DoNotOptimize(r = m.match(pair.first, pair.second));
  state.SetLabel(sp::to_string(r.status) + ", " + std::to_string(r.inliers) + " inliers");
}
BENCHMARK(BM_MatchPairShipped)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

// The pose from one pair's assignment: arg 0 RANSAC over the mutual matches, 1 the consensus over the
// candidates (matcher/consensus.hpp; ~2300 candidates), 2 RANSAC refitted on the candidates
// (ransac_then_consensus, sp_match's default). A real pair 1 frame apart when ../shared is present,
// else a simulated pair 5 frames (~4 m) apart; the shipped weights when present, so that the candidates are
// those of a trained network.
void BM_Pose(benchmark::State& state) {
  static const std::pair<sp::PointCloud, sp::PointCloud> pair = scan_pair(1);
  const std::string weights = sp::default_weights_path();
  sp::MatcherConfig cfg = config(1, 1);
  const sp::StickyPillarsMatcher m = weights.empty()
      ? sp::StickyPillarsMatcher(cfg, sp::StickyPillarsNet(sp::random_model(sp::ModelDims{}, 1)))
      : sp::StickyPillarsMatcher(cfg, weights);
  const sp::ScanFeatures a = m.describe(pair.first), b = m.describe(pair.second);
  Eigen::MatrixXf s, log_p;
  m.network().scores(a.keypoints.xyz, a.pillars, b.keypoints.xyz, b.pillars, s);
  sp::Sinkhorn(cfg.sinkhorn).solve(s, m.network().bin_score(), log_p);
  const std::vector<sp::Match> matches = sp::extract_matches(log_p, cfg.matching);
  const char* estimators[] = {"ransac", "consensus", "ransac_then_consensus"};
  cfg.pose.estimator = estimators[state.range(0)];
  for (auto _ : state)
    benchmark::DoNotOptimize(sp::pose_from_assignment(a.keypoints.xyz, b.keypoints.xyz, log_p, matches, cfg.pose));
  state.SetLabel(cfg.pose.estimator + (weights.empty() ? ", random weights" : ""));
}
BENCHMARK(BM_Pose)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The pose's ground step (matcher/ground.hpp): arg 0 one scan's ground heights (in describe), 1 laying one
// scan's heights on another's (after the estimator), the real and the simulated scan from identity.
void BM_Ground(benchmark::State& state) {
  const sp::GroundAlignConfig cfg;
  if (state.range(0) == 0) {
    for (auto _ : state) benchmark::DoNotOptimize(sp::ground_heights(scan(0), cfg));
    return;
  }
  const sp::GroundHeights a = sp::ground_heights(scan(0), cfg), b = sp::ground_heights(scan(1), cfg);
  for (auto _ : state) benchmark::DoNotOptimize(sp::align_ground(a, b, sp::Pose::Identity(), cfg));
}
BENCHMARK(BM_Ground)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
