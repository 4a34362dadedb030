#include "simulator/lidar.hpp"

#include <algorithm>
#include <cmath>

#include "common/error.hpp"
#include "simulator/random.hpp"

namespace sp {
namespace {
constexpr double kDeg = M_PI / 180.0;

// Slab test of a ray from the origin against an axis-aligned box.
bool ray_hits_box(const Eigen::Vector3f& d, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  float t0 = 0.f, t1 = 1e9f;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-9f) {
      if (0.f < lo[k] || 0.f > hi[k]) return false;
      continue;
    }
    float a = lo[k] / d[k], b = hi[k] / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a), t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  return true;
}
}  // namespace

Hdl64Model::Hdl64Model(const SensorConfig& c) : cfg_(c) {
  if (c.upper_top_deg <= c.upper_bottom_deg || c.lower_top_deg <= c.lower_bottom_deg)
    throw Error("sensor config: each laser block needs top_deg > bottom_deg");
  if (c.ego_occluders_deg.size() % 4 != 0)
    throw Error("sensor config: ego_occluders_deg holds " + std::to_string(c.ego_occluders_deg.size()) +
                " numbers; it needs groups of four (azimuth_min, azimuth_max, elevation_min, elevation_max)");
  for (std::size_t k = 0; k < c.ego_occluders_deg.size(); k += 4)
    if (c.ego_occluders_deg[k] >= c.ego_occluders_deg[k + 1] || c.ego_occluders_deg[k + 2] >= c.ego_occluders_deg[k + 3])
      throw Error("sensor config: ego_occluders_deg window " + std::to_string(k / 4) + " needs min < max in both angles");
  Rng rng(0x68646c3634ull);  // fixed: the "calibration" of this unit, the same for every sequence
  for (int i = 0; i < kLasers; ++i) {
    const bool upper = i < 32;
    const double top = upper ? c.upper_top_deg : c.lower_top_deg;
    const double bottom = upper ? c.upper_bottom_deg : c.lower_bottom_deg;
    const double f = double(i % 32) / 31.0;
    const double jitter = c.elevation_jitter_deg * rng.uniform(-1.0, 1.0);
    elevation_.push_back((top + f * (bottom - top) + jitter) * kDeg);
    // HDL-64E lasers differ in intensity response; KITTI's reflectance shows it ring to ring.
    gain_.push_back(1.0 + c.laser_gain_spread * rng.uniform(-1.0, 1.0));
  }
  detection_threshold_ = c.detection_reference / (c.max_range * c.max_range);
  // A stream of its own, so that the beams above stay those of every earlier unit.
  Rng unit(hash_combine(0x756e6974ull, std::uint64_t(c.unit_seed)));
  for (int i = 0; i < kLasers; ++i) height_error_.push_back(float(c.laser_height_error * unit.normal()));
}

Eigen::Vector3f Hdl64Model::reported(int laser, const Eigen::Vector3f& p) const {
  Eigen::Vector3f q = p;
  if (cfg_.elevation_bias_deg != 0.0) {  // KITTI's intrinsic artefact: every point reported slightly too low
    const float bias = float(cfg_.elevation_bias_deg * M_PI / 180.0);
    const float h = std::hypot(q.x(), q.y()), r = q.norm();
    const float el = std::atan2(q.z(), h) - bias;
    const float k = h > 1e-6f ? r * std::cos(el) / h : 0.f;
    q = Eigen::Vector3f(q.x() * k, q.y() * k, r * std::sin(el));
  }
  q.z() += height_error_[std::size_t(laser)];
  return q;
}

Eigen::Vector3f Hdl64Model::direction(int laser, int column, std::uint64_t key) const {
  const double az = 2.0 * M_PI * double(column) / double(cfg_.columns) +
                    cfg_.azimuth_jitter_deg * kDeg * (2.0 * ray_uniform(key, 101) - 1.0);
  const double el = elevation_[std::size_t(laser)];
  return Eigen::Vector3f(float(std::cos(el) * std::cos(az)), float(std::cos(el) * std::sin(az)), float(std::sin(el)));
}

void Hdl64Model::mix_depth_edges(PointCloud& ring, const std::vector<int>& columns,
                                 const std::vector<std::uint64_t>& keys) const {
  if (cfg_.mixed_pixel_probability <= 0.0) return;
  auto range = [](const PointXYZI& p) { return std::sqrt(double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z); };
  for (std::size_t i = 0; i + 1 < ring.size(); ++i) {
    if (columns[i + 1] - columns[i] != 1) continue;
    const double ra = range(ring[i]), rb = range(ring[i + 1]);
    if (std::abs(ra - rb) <= cfg_.mixed_pixel_jump) continue;
    const std::size_t far = ra > rb ? i : i + 1;
    if (ray_uniform(keys[far], 401) >= cfg_.mixed_pixel_probability) continue;
    const double near_r = std::min(ra, rb), far_r = std::max(ra, rb);
    const double mixed = near_r + (0.25 + 0.5 * ray_uniform(keys[far], 402)) * (far_r - near_r);
    const float k = float(mixed / far_r);
    ring[far].x *= k, ring[far].y *= k, ring[far].z *= k;
    ++i;  // the moved point is no edge's far side again
  }
}

bool Hdl64Model::hits_ego_vehicle(const Eigen::Vector3f& d) const {
  if (d.z() >= 0) return false;
  if (!cfg_.ego_occluders_deg.empty()) {
    double az = std::atan2(double(d.y()), double(d.x())) / kDeg;
    if (az < 0) az += 360.0;
    const double el = std::asin(std::clamp(double(d.z()), -1.0, 1.0)) / kDeg;
    const auto& w = cfg_.ego_occluders_deg;
    for (std::size_t k = 0; k < w.size(); k += 4)
      if (az >= w[k] && az <= w[k + 1] && el >= w[k + 2] && el <= w[k + 3]) return true;
  }
  const float w = float(cfg_.ego_half_width), ground = float(-cfg_.mount_height);
  const Eigen::Vector3f hood_lo(float(cfg_.ego_hood_rear), -w, ground), hood_hi(float(cfg_.ego_hood_front), w, float(cfg_.ego_hood_top));
  const Eigen::Vector3f trunk_lo(float(cfg_.ego_trunk_rear), -w, ground), trunk_hi(float(cfg_.ego_trunk_front), w, float(cfg_.ego_trunk_top));
  return ray_hits_box(d, hood_lo, hood_hi) || ray_hits_box(d, trunk_lo, trunk_hi);
}

std::optional<Hdl64Model::Return> Hdl64Model::measure(int laser, float range, float cos_inc, float albedo,
                                                      Material m, std::uint64_t key) const {
  const double gain = gain_[std::size_t(laser)];
  if (ray_uniform(key, 201) < cfg_.dropout_probability) return std::nullopt;
  // Apparent reflectance: diffuse surfaces dim towards grazing incidence, retro-reflectors do not.
  const double rho = gain * (material_properties(m).retroreflective ? albedo : albedo * (0.55 + 0.45 * cos_inc));
  // Received power ~ rho / r^2 against the detection threshold, with a soft edge.
  const double r = std::max(double(range), 0.5);
  const double margin = std::log(std::max(rho, 1e-6) / (r * r) / detection_threshold_);
  const double p_detect = 1.0 / (1.0 + std::exp(-margin / cfg_.detection_softness));
  if (ray_uniform(key, 202) > p_detect) return std::nullopt;
  const double measured = range + cfg_.range_noise_sigma * ray_normal(key, 203);
  if (measured < cfg_.min_range || measured > cfg_.max_range) return std::nullopt;
  const double intensity = std::clamp(rho * (1.0 + cfg_.intensity_noise * ray_normal(key, 204)), 0.0, 1.0);
  return Return{float(measured), float(intensity)};
}

}  // namespace sp
