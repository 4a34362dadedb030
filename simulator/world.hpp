#pragma once
// The procedural world around a route: road cross-section (lanes, markings, parking, curbs, sidewalks or
// verges), cross streets at grid crossings, terrain with relief, building facades with setbacks, gaps,
// pilasters, floor bands, windows and balconies, walls, fences, hedges, poles, signs, trees with irregular
// crowns, forests, guard rails, median barriers, noise barriers, parked cars, and moving vehicles.
#include <cstdint>
#include <optional>
#include <vector>

#include "simulator/mesh.hpp"
#include "simulator/route.hpp"
#include "simulator/sim_config.hpp"

namespace sp {

// A moving vehicle: one of the world's prototypes driving along the route.
struct Actor {
  int prototype = 0;
  float albedo_scale = 1.f;
  double lateral = 0;       // lane centre offset from the ego lane (m, left positive)
  bool oncoming = false;
  bool follows_ego = false; // lead vehicle: s = s_ego + gap(t)
  double s0 = 0, speed = 0; // otherwise s = s0 +/- speed t
  double gap = 25, gap_amplitude = 0, gap_omega = 0, gap_phase = 0;
};

struct World {
  MeshSet static_meshes;
  std::vector<MeshSet> prototypes;  // vehicle meshes in the vehicle frame (x forward, z up, origin on ground)
  std::vector<Actor> actors;
};

World build_world(const Route& route, const WorldConfig& config, std::uint64_t seed);

// World pose of an actor at time t (ego at arc length s_ego); nullopt when it has left the road.
std::optional<Pose> actor_pose(const Actor& actor, const RoadPath& path, double t, double s_ego);

// A vehicle mesh (sedan, SUV, van, truck by `kind`) placed with pose T into `out`.
void add_vehicle(MeshSet& out, const Pose& T, int kind, float albedo, Rng& rng);
constexpr int kVehicleKinds = 4;

}  // namespace sp
