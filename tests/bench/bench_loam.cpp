// Google Benchmark of the A-LOAM stages on a real KITTI scan pair (../shared/kitti, when present) and a
// simulated one: feature extraction, the frame-to-frame front-end, and scan-to-map mapping.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "data/sequence.hpp"
#include "mapping/laser_mapping.hpp"
#include "odometry/laser_odometry.hpp"
#include "simulator/simulator.hpp"

namespace {

std::pair<sp::PointCloud, sp::PointCloud> scans(bool real) {
  if (real) {
    const std::string root = std::string(SP_SHARED_DIR) + "/kitti";
    if (!std::filesystem::exists(root + "/sequences/00/velodyne/000001.bin")) return {};
    const sp::KittiSequence seq(root, "00");
    return {seq.cloud(0), seq.cloud(1)};
  }
  sp::SimulatorConfig cfg = sp::load_simulator_config("", "urban");
  cfg.frames = 22;
  auto sim = sp::ScanSimulator::procedural(cfg);
  return {sim->render(20), sim->render(21)};
}

void BM_Features(benchmark::State& state) {
  const auto [a, b] = scans(state.range(0));
  if (a.empty()) return state.SkipWithError("no real KITTI scans");
  for (auto _ : state) benchmark::DoNotOptimize(sp::extract_features(b, sp::FeatureConfig{}));
}

void BM_FrontEnd(benchmark::State& state) {
  const auto [a, b] = scans(state.range(0));
  if (a.empty()) return state.SkipWithError("no real KITTI scans");
  const sp::Features fa = sp::extract_features(a, {}), fb = sp::extract_features(b, {});
  for (auto _ : state) {
    sp::LaserOdometry odometry(sp::LaserOdometryConfig{});
    odometry.estimate(fa);
    benchmark::DoNotOptimize(odometry.estimate(fb));
  }
}

void BM_Mapping(benchmark::State& state) {
  const auto [a, b] = scans(state.range(0));
  if (a.empty()) return state.SkipWithError("no real KITTI scans");
  const sp::Features fa = sp::extract_features(a, {}), fb = sp::extract_features(b, {});
  for (auto _ : state) {
    state.PauseTiming();
    sp::LaserMapping mapping(sp::MappingConfig{});
    mapping.process(fa, sp::Pose::Identity());
    state.ResumeTiming();
    benchmark::DoNotOptimize(mapping.process(fb, sp::Pose::Identity()));
  }
}

}  // namespace

// Argument 1: real KITTI scans 0 -> 1 of sequence 00; 0: simulated urban scans.
BENCHMARK(BM_Features)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FrontEnd)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Mapping)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
