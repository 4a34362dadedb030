#include "simulator/simulator.hpp"

#include <omp.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "common/error.hpp"
#include "common/log.hpp"
#include "common/progress.hpp"
#include "common/timing.hpp"
#include "data/frames.hpp"
#include "simulator/random.hpp"
#include "simulator/reference_error.hpp"

namespace sp {
namespace fs = std::filesystem;

SimulatorConfig load_simulator_config(const std::string& path, const std::string& profile_override,
                                      const std::string& realism_override) {
  SimulatorConfig cfg;
  if (!path.empty()) cfg = load_config<SimulatorConfig>(path);  // validates keys and ranges once
  const std::string profile = profile_override.empty() ? cfg.profile : profile_override;
  const std::string realism = realism_override.empty() ? cfg.realism : realism_override;
  apply_profile(profile, cfg.world, cfg.route);
  apply_realism(realism, cfg.sensor, cfg.reference);
  if (!path.empty()) {  // the file's explicit values override the presets
    ConfigReader reader = ConfigReader::from_file(path);
    cfg.visit(reader);
  }
  cfg.profile = profile;
  cfg.realism = realism;
  return cfg;
}

Calibration simulator_calibration() {
  Calibration c;
  // Camera 0 looks forward: x_cam = -y_velo, y_cam = -z_velo, z_cam = x_velo, mounted 0.27 m ahead of
  // and 0.08 m below the LiDAR, with a mounting rotation of a few tenths of a degree as on a real rig.
  Eigen::Matrix3d axes;
  axes << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  const Eigen::Matrix3d mount = (Eigen::AngleAxisd(0.0035, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(-0.0052, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(0.0021, Eigen::Vector3d::UnitZ()))
                                    .toRotationMatrix();
  c.Tr.linear() = mount * axes;
  c.Tr.translation() = Eigen::Vector3d(-0.004, -0.076, -0.271);
  const double f = 720.0, cx = 610.0, cy = 185.0, baseline = 0.537;
  for (int k = 0; k < 4; ++k) {
    c.P[k] << f, 0, cx, 0, 0, f, cy, 0, 0, 0, 1, 0;
    c.has_P[k] = true;
  }
  c.P[1](0, 3) = -f * baseline;
  c.P[2](0, 3) = f * 0.06;
  c.P[3](0, 3) = -f * (baseline - 0.06);
  return c;
}

ScanSimulator::ScanSimulator(const SimulatorConfig& config, Route route, World world)
    : cfg_(config), route_(std::move(route)), world_(std::move(world)), sensor_(config.sensor), caster_(config.threads) {
  caster_.set_static(world_.static_meshes);
  std::vector<int> proto_ids;
  for (const auto& p : world_.prototypes) proto_ids.push_back(caster_.add_prototype(p));
  for (const auto& a : world_.actors) instances_.push_back(caster_.add_instance(proto_ids.at(std::size_t(a.prototype)), a.albedo_scale));
  caster_.commit();
}

std::unique_ptr<ScanSimulator> ScanSimulator::procedural(const SimulatorConfig& config) {
  return along(config, make_procedural_route(config.route, config.world, config.sensor, config.frames,
                                             std::uint64_t(config.seed)));
}

std::unique_ptr<ScanSimulator> ScanSimulator::along(const SimulatorConfig& config, Route route) {
  World world = build_world(route, config.world, std::uint64_t(config.seed));
  return std::make_unique<ScanSimulator>(config, std::move(route), std::move(world));
}

Route route_along_camera_poses(const std::vector<Pose>& P_cam, const Pose& Tr, const SimulatorConfig& config,
                               ClimbLimit* held) {
  return route_from_lidar_poses(limit_climb(lidar_poses_from_camera(P_cam, Tr), config.route.pose_max_climb_deg, held),
                                config.sensor);
}

Pose ScanSimulator::sensor_pose_at(std::size_t i, double fraction) const {
  const auto& T = route_.T_w_lidar;
  if (fraction == 0.0 || T.size() < 2) return T[i];
  // Interpolate towards the next frame (extrapolate past the last one) for motion distortion.
  const std::size_t a = std::min(i, T.size() - 2);
  const double f = double(i - a) + fraction;
  const Eigen::Quaterniond qa(T[a].linear()), qb(T[a + 1].linear());
  Pose out = Pose::Identity();
  out.linear() = qa.slerp(f, qb).toRotationMatrix();
  out.translation() = T[a].translation() + f * (T[a + 1].translation() - T[a].translation());
  return out;
}

PointCloud ScanSimulator::render(std::size_t frame) {
  if (frame >= frames()) throw Error("simulator: frame " + std::to_string(frame) + " out of range");
  const double t = route_.times[frame];
  for (std::size_t k = 0; k < world_.actors.size(); ++k) {
    const auto T = actor_pose(world_.actors[k], route_.path, t, route_.s_of_frame[frame]);
    caster_.set_instance_enabled(instances_[k], T.has_value());
    if (T) caster_.set_instance_pose(instances_[k], *T);
  }
  caster_.commit();

  const Pose T_w = route_.T_w_lidar[frame];
  const Pose T_s_w = T_w.inverse();
  const int columns = sensor_.columns();
  const float t_near = float(cfg_.sensor.min_range), t_far = float(cfg_.sensor.max_range);
  const std::uint64_t frame_key = hash_combine(std::uint64_t(cfg_.seed), frame);
  std::vector<PointCloud> rings(Hdl64Model::kLasers);

#pragma omp parallel for schedule(dynamic, 1) num_threads(cfg_.threads > 0 ? cfg_.threads : omp_get_max_threads())
  for (int laser = 0; laser < Hdl64Model::kLasers; ++laser) {
    PointCloud& ring = rings[std::size_t(laser)];
    ring.reserve(std::size_t(columns));
    std::vector<int> column_of;
    std::vector<std::uint64_t> key_of;
    for (int c = 0; c < columns; ++c) {
      const std::uint64_t key = hash_combine(frame_key, std::uint64_t(laser) * 100000u + std::uint64_t(c));
      const Eigen::Vector3f dir_s = sensor_.direction(laser, c, key);
      if (sensor_.hits_ego_vehicle(dir_s)) continue;
      const Pose T_w_beam = cfg_.sensor.motion_distortion ? sensor_pose_at(frame, double(c) / columns) : T_w;
      const Eigen::Vector3f origin = T_w_beam.translation().cast<float>();
      const Eigen::Vector3f dir = (T_w_beam.linear().cast<float>() * dir_s).normalized();
      // Follow the beam through porous surfaces (foliage, glass, mesh fences) up to a few times.
      float travelled = 0.f, near = t_near;
      RayHit hit;
      bool accepted = false;
      for (int bounce = 0; bounce < 4; ++bounce) {
        hit = caster_.cast(origin + dir * travelled, dir, near, t_far - travelled);
        if (!hit.hit) break;
        travelled += hit.t;
        const double pass = material_properties(hit.material).pass_through;
        if (pass > 0 && ray_uniform(key, 300 + std::uint64_t(bounce)) < pass) {
          travelled += 0.02f;
          near = 0.f;
          continue;
        }
        accepted = true;
        break;
      }
      if (!accepted) continue;
      const float cos_inc = std::abs(hit.normal.dot(dir));
      const auto ret = sensor_.measure(laser, travelled, cos_inc, hit.albedo, hit.material, key);
      if (!ret) continue;
      Eigen::Vector3f p;
      if (cfg_.sensor.motion_distortion) {  // world point back into the frame-time sensor frame
        const Eigen::Vector3d pw = origin.cast<double>() + dir.cast<double>() * double(ret->range);
        p = (T_s_w * pw).cast<float>();
      } else {
        p = dir_s * ret->range;
      }
      p = sensor_.reported(laser, p);
      ring.push_back({p.x(), p.y(), p.z(), ret->intensity});
      column_of.push_back(c);
      key_of.push_back(key);
    }
    sensor_.mix_depth_edges(ring, column_of, key_of);
  }
  PointCloud out;
  std::size_t total = 0;
  for (const auto& r : rings) total += r.size();
  out.reserve(total);
  for (const auto& r : rings) out.insert(out.end(), r.begin(), r.end());
  return out;
}

SequenceResult simulate_sequence(const SequenceRequest& req) {
  const SimulatorConfig& cfg = req.config;
  if (!is_known_profile(cfg.profile)) throw Error("unknown profile '" + cfg.profile + "'");
  Stopwatch sw;
  const Calibration calib = req.calib_file.empty() ? simulator_calibration() : read_calib(req.calib_file);
  const auto seed = std::uint64_t(cfg.seed);
  Route route;
  if (req.poses_file.empty()) {
    route = make_procedural_route(cfg.route, cfg.world, cfg.sensor, cfg.frames, seed);
  } else {
    std::vector<Pose> cam = read_poses(req.poses_file);
    if (cam.size() > std::size_t(cfg.frames)) cam.resize(std::size_t(cfg.frames));
    ClimbLimit held;
    route = route_along_camera_poses(cam, calib.Tr, cfg, &held);
    if (held.steps > 0) {
      char what[160];
      std::snprintf(what, sizeof what, ": %d steps climb more than %.1f deg in the vehicle frame; %.2f m of height "
                    "removed (route.pose_max_climb_deg)", held.steps, cfg.route.pose_max_climb_deg, held.removed_m);
      log_warn(req.poses_file + what);
    }
  }
  World world = build_world(route, cfg.world, seed);
  SequenceResult res;
  res.triangles = world.static_meshes.triangle_count();
  res.route_length_m = route.s_of_frame.back() - route.s_of_frame.front();
  ScanSimulator sim(cfg, std::move(route), std::move(world));
  res.seconds_world = sw.elapsed_ms() / 1000.0;

  const fs::path seq_dir = fs::path(req.output_root) / "sequences" / req.sequence;
  fs::create_directories(seq_dir / "velodyne");
  fs::create_directories(fs::path(req.output_root) / "poses");
  // Stale scans of a longer earlier run would make the sequence inconsistent. Without scans the ones there
  // stay: the trajectory files of the same world are written anew (a reference with other errors).
  if (req.scans)
    for (const auto& e : fs::directory_iterator(seq_dir / "velodyne"))
      if (e.path().extension() == ".bin") fs::remove(e.path());
  write_calib((seq_dir / "calib.txt").string(), calib);
  write_times((seq_dir / "times.txt").string(), sim.route().times);
  write_text_file((seq_dir / "simulator.yaml").string(), config_to_yaml(cfg));

  // Ground truth in KITTI's convention: camera-0 poses relative to frame 0. A reference with errors
  // (cfg.reference) goes to poses/, as KITTI's does, and the exact trajectory to truth/ for training labels.
  const Pose T0_inv = sim.route().T_w_lidar.front().inverse();
  PoseFileWriter gt((fs::path(req.output_root) / "poses" / (req.sequence + ".txt")).string());
  const fs::path truth_path = fs::path(req.output_root) / "truth" / (req.sequence + ".txt");
  std::optional<PoseFileWriter> truth;
  std::optional<ReferenceErrors> reference;
  if (cfg.reference.exact()) {
    fs::remove(truth_path);  // a stale one of an earlier run would contradict poses/
  } else {
    fs::create_directories(truth_path.parent_path());
    truth.emplace(truth_path.string());
    reference.emplace(cfg.reference, seed);
  }
  ProgressBar bar("simulate " + req.sequence, sim.frames(), req.progress);
  Stopwatch scans;
  for (std::size_t i = 0; i < sim.frames(); ++i) {
    if (req.scans) {
      const PointCloud cloud = sim.render(i);
      write_velodyne_bin((seq_dir / "velodyne" / frame_file_name(i)).string(), cloud);
      res.points += cloud.size();
    }
    const Pose exact = camera_pose_from_lidar(T0_inv * sim.route().T_w_lidar[i], calib.Tr);
    gt.write(reference ? reference->next(exact) : exact);
    if (truth) truth->write(exact);
    bar.update(i + 1);
  }
  bar.finish();
  res.seconds_scans = scans.elapsed_ms() / 1000.0;
  res.frames = sim.frames();
  res.sequence_dir = seq_dir.string();
  return res;
}

}  // namespace sp
