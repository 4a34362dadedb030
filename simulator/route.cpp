#include "simulator/route.hpp"

#include <algorithm>
#include <cmath>

#include "common/error.hpp"
#include "simulator/random.hpp"

namespace sp {
namespace {

constexpr double kPathSpacing = 1.0;      // m between path samples
constexpr double kFineStep = 0.25;        // m, 2-D polyline construction step
constexpr double kRoadMargin = 120.0;     // m of road laid before the first and after the last frame

// 2-D centre line under construction: points every kFineStep metres.
struct Polyline2 {
  std::vector<Eigen::Vector2d> pts;
  double heading = 0;

  Eigen::Vector2d tip() const { return pts.back(); }
  Eigen::Vector2d dir() const { return {std::cos(heading), std::sin(heading)}; }
  void straight(double length) {
    const int n = std::max(1, int(std::round(length / kFineStep)));
    const Eigen::Vector2d step = dir() * (length / n);
    for (int i = 0; i < n; ++i) pts.push_back(tip() + step);
  }
  void arc(double radius, double angle) {  // angle > 0 turns left
    const double arc_len = radius * std::abs(angle);
    const int n = std::max(2, int(std::round(arc_len / kFineStep)));
    const double dth = angle / n;
    for (int i = 0; i < n; ++i) {
      const double mid = heading + 0.5 * dth;
      pts.push_back(tip() + Eigen::Vector2d(std::cos(mid), std::sin(mid)) * (arc_len / n));
      heading += dth;
    }
  }
  double length() const { return double(pts.size() - 1) * kFineStep; }
};

// Grid route: random streets at random spacing; at each crossing go straight or turn.
Polyline2 grid_polyline(const RouteConfig& rc, double needed, Rng& rng, std::vector<double>& crossings) {
  Polyline2 pl;
  pl.pts.push_back({0, 0});
  pl.heading = 0;
  // The first crossing comes after a partial block; the car starts mid-block.
  double to_next = rng.uniform(0.3, 0.8) * rng.uniform(rc.block_min, rc.block_max);
  const double R = rc.turn_radius;
  while (pl.length() < needed) {
    const bool turn = rng.chance(rc.turn_probability) && to_next > R;
    if (turn) {
      pl.straight(to_next - R);
      crossings.push_back(pl.length() + R * M_PI_4);  // the corner's midpoint
      pl.arc(R, rng.chance(0.5) ? M_PI_2 : -M_PI_2);
      to_next = rng.uniform(rc.block_min, rc.block_max) - R;
    } else {
      pl.straight(to_next);
      crossings.push_back(pl.length());
      to_next = rng.uniform(rc.block_min, rc.block_max);
    }
  }
  return pl;
}

// Open-road route: straights and arcs of random radius and angle.
Polyline2 road_polyline(const RouteConfig& rc, double needed, Rng& rng) {
  Polyline2 pl;
  pl.pts.push_back({0, 0});
  while (pl.length() < needed) {
    pl.straight(rng.uniform(rc.straight_min, rc.straight_max));
    const double angle = rng.uniform(rc.arc_angle_min_deg, rc.arc_angle_max_deg) * M_PI / 180.0;
    pl.arc(rng.uniform(rc.arc_radius_min, rc.arc_radius_max), rng.chance(0.5) ? angle : -angle);
  }
  return pl;
}

// Gentle grades: a sum of three sinusoids whose slopes add up to at most max_slope.
struct Elevation {
  double A[3], k[3], phi[3];
  Elevation(double max_slope, Rng& rng) {
    const double wavelengths[3] = {rng.uniform(500, 900), rng.uniform(200, 400), rng.uniform(90, 160)};
    for (int i = 0; i < 3; ++i) {
      k[i] = 2.0 * M_PI / wavelengths[i];
      A[i] = max_slope / 3.0 / k[i] * rng.uniform(0.4, 1.0);
      phi[i] = rng.uniform(0, 2 * M_PI);
    }
  }
  double z(double s) const {
    double v = 0;
    for (int i = 0; i < 3; ++i) v += A[i] * (std::sin(k[i] * s + phi[i]) - std::sin(phi[i]));
    return v;
  }
};

double wrap_angle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

// Road frame of a sample from its tangent and an approximate up vector.
void complete_frame(PathSample& p, const Eigen::Vector3d& up_hint) {
  p.tangent.normalize();
  p.left = up_hint.cross(p.tangent).normalized();
  p.up = p.tangent.cross(p.left).normalized();
}

void fill_curvature(std::vector<PathSample>& samples) {
  for (std::size_t i = 1; i + 1 < samples.size(); ++i) {
    const auto& a = samples[i - 1].tangent;
    const auto& b = samples[i + 1].tangent;
    const double dyaw = wrap_angle(std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x()));
    samples[i].curvature = dyaw / (samples[i + 1].s - samples[i - 1].s);
  }
}

}  // namespace

RoadPath::RoadPath(std::vector<PathSample> samples, double spacing) : samples_(std::move(samples)), spacing_(spacing) {
  if (samples_.size() < 2) throw Error("road path needs at least two samples");
}

PathSample RoadPath::at(double s) const {
  const double u = std::clamp((s - s_begin()) / spacing_, 0.0, double(samples_.size() - 1));
  const auto i = std::min(std::size_t(u), samples_.size() - 2);
  const double f = u - double(i);
  const PathSample &a = samples_[i], &b = samples_[i + 1];
  PathSample p;
  p.s = s;
  p.ground = a.ground + f * (b.ground - a.ground);
  p.tangent = a.tangent + f * (b.tangent - a.tangent);
  p.curvature = a.curvature + f * (b.curvature - a.curvature);
  complete_frame(p, a.up + f * (b.up - a.up));
  return p;
}

Pose vehicle_pose_on_road(const PathSample& sample, double lateral, double heading_offset) {
  Eigen::Matrix3d R;
  R.col(0) = sample.tangent;
  R.col(1) = sample.left;
  R.col(2) = sample.up;
  R = R * Eigen::AngleAxisd(heading_offset, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = sample.ground + sample.left * lateral;
  return T;
}

Route make_procedural_route(const RouteConfig& rc, const WorldConfig& wc, const SensorConfig& sc, int frames,
                            std::uint64_t seed) {
  if (frames < 1) throw Error("route needs at least one frame");
  Rng rng(hash_combine(seed, 0x726f757465ull));
  const double dt = 1.0 / sc.rate_hz;
  const double max_speed = rc.cruise_speed * (1.0 + rc.speed_variation);
  const double needed = frames * dt * max_speed + 2 * kRoadMargin + 50.0;

  Route route;
  std::vector<double> crossings;
  Polyline2 pl = rc.grid ? grid_polyline(rc, needed, rng, crossings) : road_polyline(rc, needed, rng);

  // Resample to the path spacing; the first kRoadMargin metres lie behind the car's start.
  const Elevation elev(wc.max_slope, rng);
  std::vector<PathSample> samples;
  const double total = pl.length();
  for (double d = 0; d <= total; d += kPathSpacing) {
    const auto i = std::min(std::size_t(d / kFineStep), pl.pts.size() - 2);
    const Eigen::Vector2d a = pl.pts[i], b = pl.pts[i + 1];
    const double f = d / kFineStep - double(i);
    const Eigen::Vector2d xy = a + f * (b - a);
    const double s = d - kRoadMargin;
    PathSample p;
    p.s = s;
    p.ground = {xy.x(), xy.y(), elev.z(s)};
    const double slope = (elev.z(s + 0.5) - elev.z(s - 0.5));
    const Eigen::Vector2d t2 = (b - a).normalized();
    p.tangent = Eigen::Vector3d(t2.x(), t2.y(), slope);
    complete_frame(p, Eigen::Vector3d::UnitZ());
    samples.push_back(p);
  }
  fill_curvature(samples);
  for (double c : crossings) route.intersections.push_back(c - kRoadMargin);
  route.path = RoadPath(std::move(samples), kPathSpacing);

  // Speed profile on the path grid: cruise with slow variation, curve limit, stops at some crossings,
  // then forward (acceleration) and backward (braking) passes.
  const auto& S = route.path.samples();
  const std::size_t n = S.size();
  std::vector<double> v(n);
  const double var_k = 2 * M_PI / rng.uniform(150, 400), var_phi = rng.uniform(0, 2 * M_PI);
  for (std::size_t i = 0; i < n; ++i) {
    const double cruise = rc.cruise_speed * (1.0 + rc.speed_variation * std::sin(var_k * S[i].s + var_phi));
    const double kappa = std::abs(S[i].curvature);
    v[i] = kappa > 1e-6 ? std::min(cruise, std::sqrt(rc.max_lateral_accel / kappa)) : cruise;
  }
  std::vector<std::pair<double, double>> stops;  // (s, duration)
  for (double c : route.intersections)
    if (c > 5 && rng.chance(rc.stop_probability))
      stops.push_back({c - 8.0, rng.uniform(rc.stop_duration_min, rc.stop_duration_max)});
  auto index_of = [&](double s) { return std::size_t(std::clamp((s - S.front().s) / kPathSpacing, 0.0, double(n - 1))); };
  for (const auto& st : stops) v[index_of(st.first)] = 0.0;
  const std::size_t start = index_of(0.0);
  // KITTI drives start anywhere from standing to moving (0.09-1.0 m a frame in 00-10): not at cruise speed.
  v[start] = std::min(v[start], rng.uniform(0.0, rc.start_speed_max) * rc.cruise_speed);
  for (std::size_t i = start + 1; i < n; ++i)
    v[i] = std::min(v[i], std::sqrt(v[i - 1] * v[i - 1] + 2 * rc.accel * kPathSpacing));
  for (std::size_t i = n - 1; i-- > start;)
    v[i] = std::min(v[i], std::sqrt(v[i + 1] * v[i + 1] + 2 * rc.decel * kPathSpacing));

  // Integrate s(t) at the frame rate with sub-steps; dwell at each stop.
  auto speed_at = [&](double s) {
    const double u = std::clamp((s - S.front().s) / kPathSpacing, 0.0, double(n - 1));
    const auto i = std::min(std::size_t(u), n - 2);
    return v[i] + (u - double(i)) * (v[i + 1] - v[i]);
  };
  double s = 0, t = 0, dwell = 0;
  std::size_t next_stop = 0;
  constexpr int kSub = 20;
  for (int f = 0; f < frames; ++f) {
    route.times.push_back(t);
    route.s_of_frame.push_back(s);
    const PathSample p = route.path.at(s);
    Pose T = vehicle_pose_on_road(p, 0.0, 0.0);
    T.translation() += p.up * sc.mount_height;
    route.T_w_lidar.push_back(T);
    for (int k = 0; k < kSub; ++k) {
      const double h = dt / kSub;
      if (dwell > 0) {
        dwell -= h;
        continue;
      }
      s += std::max(speed_at(s), 0.4) * h;  // creep through the v = 0 sample
      if (next_stop < stops.size() && s >= stops[next_stop].first) {
        s = stops[next_stop].first;
        dwell = stops[next_stop].second;
        ++next_stop;
      }
    }
    t += dt;
  }
  if (s > route.path.s_end() - 10) throw Error("internal: procedural route too short for the frame count");
  return route;
}

std::vector<Pose> limit_climb(const std::vector<Pose>& T_w_lidar, double max_climb_deg, ClimbLimit* report) {
  ClimbLimit r;
  std::vector<Pose> out = T_w_lidar;
  const double slope = std::tan(max_climb_deg * M_PI / 180.0);
  for (std::size_t i = 1; i < T_w_lidar.size() && max_climb_deg < 90; ++i) {
    const Pose& prev = T_w_lidar[i - 1];
    Eigen::Vector3d b = prev.linear().transpose() * (T_w_lidar[i].translation() - prev.translation());
    const double limit = slope * b.head<2>().norm();
    if (std::abs(b.z()) > limit) {
      r.removed_m += std::abs(b.z()) - limit;
      ++r.steps;
      b.z() = std::copysign(limit, b.z());
    }
    out[i].translation() = out[i - 1].translation() + prev.linear() * b;
  }
  if (report) *report = r;
  return out;
}

Route route_from_lidar_poses(const std::vector<Pose>& T_w_lidar, const SensorConfig& sc) {
  if (T_w_lidar.empty()) throw Error("route from poses: no poses");
  Route route;
  const double dt = 1.0 / sc.rate_hz;
  // Ground points under the sensor, and their cumulative distance (standstills add nothing).
  std::vector<Eigen::Vector3d> g;
  std::vector<double> dist;
  for (std::size_t i = 0; i < T_w_lidar.size(); ++i) {
    const Pose& T = T_w_lidar[i];
    g.push_back(T.translation() - T.linear().col(2) * sc.mount_height);
    dist.push_back(i == 0 ? 0.0 : dist.back() + (g[i] - g[i - 1]).norm());
    route.times.push_back(double(i) * dt);
    route.s_of_frame.push_back(dist.back());
    route.T_w_lidar.push_back(T);
  }
  const Eigen::Vector3d fwd0 = T_w_lidar.front().linear().col(0);
  const Eigen::Vector3d fwd1 = T_w_lidar.back().linear().col(0);
  const double total = dist.back();

  std::vector<PathSample> samples;
  std::size_t j = 0;
  for (double s = -kRoadMargin; s <= total + kRoadMargin; s += kPathSpacing) {
    PathSample p;
    p.s = s;
    Eigen::Vector3d up;
    if (s <= 0 || total < 1e-6) {  // straight road behind the start (or a pure standstill)
      const double along = s <= 0 ? s : s - total;
      const Eigen::Vector3d& base = s <= 0 ? g.front() : g.back();
      const Eigen::Vector3d& dir = s <= 0 ? fwd0 : fwd1;
      p.ground = base + dir * along;
      p.tangent = dir;
      up = (s <= 0 ? T_w_lidar.front() : T_w_lidar.back()).linear().col(2);
    } else if (s >= total) {
      p.ground = g.back() + fwd1 * (s - total);
      p.tangent = fwd1;
      up = T_w_lidar.back().linear().col(2);
    } else {
      while (j + 1 < dist.size() && dist[j + 1] < s) ++j;
      const double seg = dist[j + 1] - dist[j];
      const double f = seg > 1e-9 ? (s - dist[j]) / seg : 0.0;
      p.ground = g[j] + f * (g[j + 1] - g[j]);
      p.tangent = T_w_lidar[j].linear().col(0) * (1 - f) + T_w_lidar[j + 1].linear().col(0) * f;
      up = T_w_lidar[j].linear().col(2) * (1 - f) + T_w_lidar[j + 1].linear().col(2) * f;
    }
    complete_frame(p, up);
    samples.push_back(p);
  }
  fill_curvature(samples);
  route.path = RoadPath(std::move(samples), kPathSpacing);
  return route;
}

}  // namespace sp
