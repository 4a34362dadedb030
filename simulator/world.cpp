#include "simulator/world.hpp"

#include <cmath>

#include "simulator/world_builder.hpp"

namespace sp::world_parts {

World WorldBuilder::build() {
  make_segments();
  index_ = std::make_unique<RoadIndex>(segments_);
  for (std::size_t g = 0; g < segments_.size(); ++g) build_road_surface(int(g));
  build_terrain();
  for (std::size_t g = 0; g < segments_.size(); ++g)
    for (int side : {-1, +1}) build_frontage(int(g), side);
  build_linear_features();
  build_parked_cars();
  build_forest();
  build_prototypes();
  build_actors();
  return std::move(world_);
}

}  // namespace sp::world_parts

namespace sp {

using world_parts::Vec3f;
using world_parts::WorldBuilder;


World build_world(const Route& route, const WorldConfig& config, std::uint64_t seed) {
  return WorldBuilder(route, config, seed).build();
}

std::optional<Pose> actor_pose(const Actor& a, const RoadPath& path, double t, double s_ego) {
  double s;
  if (a.follows_ego)
    s = s_ego + a.gap + a.gap_amplitude * std::sin(a.gap_omega * t + a.gap_phase);
  else
    s = a.oncoming ? a.s0 - a.speed * t : a.s0 + a.speed * t;
  if (s < path.s_begin() + 5 || s > path.s_end() - 5) return std::nullopt;
  return vehicle_pose_on_road(path.at(s), a.lateral, a.oncoming ? M_PI : 0.0);
}

void add_vehicle(MeshSet& out, const Pose& T, int kind, float albedo, Rng& rng) {
  const Eigen::Matrix3f R = T.linear().cast<float>();
  auto box = [&](Material m, const Vec3f& c, const Vec3f& half, float alb) {
    out.add_box(m, T.cast<float>() * c, R, half, alb);
  };
  auto wheel = [&](float x, float y, float r) {
    const Vec3f base = T.cast<float>() * Vec3f(x, y - 0.11f, r);
    out.add_cylinder(Material::rubber, base, R * Vec3f::UnitY(), r, 0.22f, 8, 0.06f);
  };
  float L, W, body_h, cabin_h;
  switch (kind) {
    case 0: L = float(rng.uniform(4.0, 4.9)), W = float(rng.uniform(1.7, 1.85)), body_h = 0.65f, cabin_h = 0.5f; break;   // sedan
    case 1: L = float(rng.uniform(4.3, 4.9)), W = float(rng.uniform(1.8, 1.95)), body_h = 0.85f, cabin_h = 0.6f; break;   // SUV
    case 2: L = float(rng.uniform(4.8, 5.6)), W = float(rng.uniform(1.9, 2.05)), body_h = 1.5f, cabin_h = 0.0f; break;    // van
    default: L = float(rng.uniform(7.5, 11.0)), W = 2.5f, body_h = 2.9f, cabin_h = 0.0f; break;                           // truck
  }
  const float clearance = kind == 3 ? 0.5f : 0.25f;
  const float hx = 0.5f * L, hy = 0.5f * W;
  box(Material::vehicle_body, {0, 0, clearance + 0.5f * body_h}, {hx, hy, 0.5f * body_h}, albedo);
  if (cabin_h > 0) {  // glass house with a roof
    const float cl = 0.5f * L * 0.52f, cx = -0.05f * L;
    box(Material::vehicle_glass, {cx, 0, clearance + body_h + 0.5f * cabin_h - 0.03f}, {cl, hy * 0.9f, 0.5f * cabin_h}, 0.08f);
    box(Material::vehicle_body, {cx, 0, clearance + body_h + cabin_h - 0.02f}, {cl * 0.92f, hy * 0.88f, 0.03f}, albedo);
  } else {  // van / truck windscreen
    box(Material::vehicle_glass, {hx - 0.02f, 0, clearance + body_h * 0.75f}, {0.03f, hy * 0.85f, body_h * 0.18f}, 0.08f);
  }
  // Licence plates: retroreflective.
  box(Material::sign, {hx + 0.01f, 0, clearance + 0.25f}, {0.01f, 0.26f, 0.06f}, 0.9f);
  box(Material::sign, {-hx - 0.01f, 0, clearance + 0.3f}, {0.01f, 0.26f, 0.06f}, 0.9f);
  const float r = kind == 3 ? 0.5f : 0.32f, wx = hx - (kind == 3 ? 1.2f : 0.85f);
  for (float sx : {-1.f, 1.f})
    for (float sy : {-1.f, 1.f}) wheel(sx * wx, sy * (hy - 0.05f), r);
}

}  // namespace sp
