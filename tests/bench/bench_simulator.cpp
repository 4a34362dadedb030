// Simulator and data-layer speed (Google Benchmark). Target: >= 20 scans/s on this 2-core machine.
//   build/tests/bench/bench_simulator [--benchmark_filter=Render]
#include <benchmark/benchmark.h>

#include <filesystem>

#include "data/kitti_io.hpp"
#include "data/rings.hpp"
#include "simulator/simulator.hpp"

namespace {

const char* kProfiles[] = {"urban", "residential", "highway", "country"};

// One scan rendered (ray casting, return model, assembly) per iteration; arg 0: profile, arg 1: threads.
void BM_RenderScan(benchmark::State& state) {
  sp::SimulatorConfig cfg = sp::load_simulator_config("", kProfiles[state.range(0)]);
  cfg.frames = 200;
  cfg.threads = int(state.range(1));
  auto sim = sp::ScanSimulator::procedural(cfg);
  std::size_t frame = 0, points = 0;
  for (auto _ : state) {
    const sp::PointCloud c = sim->render(frame);
    points += c.size();
    frame = (frame + 1) % sim->frames();
  }
  state.SetLabel(kProfiles[state.range(0)]);
  state.counters["scans/s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["points"] = double(points) / double(state.iterations());
}
BENCHMARK(BM_RenderScan)->ArgsProduct({{0, 1, 2, 3}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();

// Route and world construction for a 500-frame sequence.
void BM_BuildWorld(benchmark::State& state) {
  sp::SimulatorConfig cfg = sp::load_simulator_config("", kProfiles[state.range(0)]);
  cfg.frames = 500;
  for (auto _ : state) benchmark::DoNotOptimize(sp::ScanSimulator::procedural(cfg));
  state.SetLabel(kProfiles[state.range(0)]);
}
BENCHMARK(BM_BuildWorld)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseRealTime();

// Writing and reading a 120k-point scan.
void BM_WriteReadBin(benchmark::State& state) {
  sp::SimulatorConfig cfg = sp::load_simulator_config("", "urban");
  cfg.frames = 2;
  const sp::PointCloud c = sp::ScanSimulator::procedural(cfg)->render(1);
  const auto path = (std::filesystem::temp_directory_path() / "sp_bench_scan.bin").string();
  for (auto _ : state) {
    sp::write_velodyne_bin(path, c);
    benchmark::DoNotOptimize(sp::read_velodyne_bin(path));
  }
  state.counters["points"] = double(c.size());
}
BENCHMARK(BM_WriteReadBin)->Unit(benchmark::kMillisecond);

void BM_RingSplit(benchmark::State& state) {
  sp::SimulatorConfig cfg = sp::load_simulator_config("", "urban");
  cfg.frames = 2;
  const sp::PointCloud c = sp::ScanSimulator::procedural(cfg)->render(1);
  for (auto _ : state) benchmark::DoNotOptimize(sp::split_rings_by_azimuth(c));
}
BENCHMARK(BM_RingSplit)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
