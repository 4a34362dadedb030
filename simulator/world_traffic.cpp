// Traffic: the vehicle prototypes and the moving vehicles (actors) along the route.
#include "simulator/world_builder.hpp"

namespace sp::world_parts {

void WorldBuilder::build_prototypes() {
  for (int kind = 0; kind < kVehicleKinds; ++kind) {
    MeshSet m;
    add_vehicle(m, Pose::Identity(), kind, 1.0f, rng_);
    world_.prototypes.push_back(std::move(m));
  }
}

void WorldBuilder::build_actors() {
  const CrossSection& xs = segments_[0].xs;
  const double s0 = route_.path.s_begin(), s1 = route_.path.s_end();
  const double length_km = (s1 - s0) / 1000.0;
  const double cruise = std::max(5.0, (route_.s_of_frame.back() - route_.s_of_frame.front()) /
                                           std::max(1.0, route_.times.back() - route_.times.front()));
  auto random_kind = [&] { return rng_.chance(0.75) ? rng_.uniform_int(0, 1) : rng_.uniform_int(2, 3); };
  // Oncoming traffic spread along the route; it meets the ego car at various places and times.
  if (!xs.opposite_lanes.empty()) {
    const int n = int(std::round(cfg_.oncoming_per_km * length_km * 1.5));
    for (int i = 0; i < n; ++i) {
      Actor a;
      a.prototype = random_kind();
      a.albedo_scale = float(rng_.uniform(0.1, 0.7));
      a.lateral = xs.opposite_lanes[std::size_t(rng_.uniform_int(0, int(xs.opposite_lanes.size()) - 1))];
      a.oncoming = true;
      a.speed = cruise * rng_.uniform(0.7, 1.2);
      a.s0 = rng_.uniform(s0, s1 + a.speed * route_.times.back());
      world_.actors.push_back(a);
    }
  }
  // Same-direction traffic in the other lanes, overtaking or overtaken.
  if (!xs.same_lanes.empty()) {
    const int n = int(std::round(cfg_.same_direction_per_km * length_km));
    for (int i = 0; i < n; ++i) {
      Actor a;
      a.prototype = random_kind();
      a.albedo_scale = float(rng_.uniform(0.1, 0.7));
      a.lateral = xs.same_lanes[std::size_t(rng_.uniform_int(0, int(xs.same_lanes.size()) - 1))];
      a.speed = cruise * rng_.uniform(0.75, 1.25);
      a.s0 = rng_.uniform(s0, s1);
      world_.actors.push_back(a);
    }
  }
  // A lead vehicle in the ego lane, keeping a varying gap.
  if (rng_.chance(cfg_.lead_vehicle_probability)) {
    Actor a;
    a.prototype = random_kind();
    a.albedo_scale = float(rng_.uniform(0.1, 0.7));
    a.follows_ego = true;
    a.gap = rng_.uniform(18, 35);
    a.gap_amplitude = rng_.uniform(3, 10);
    a.gap_omega = 2 * M_PI / rng_.uniform(15, 40);
    a.gap_phase = rng_.uniform(0, 2 * M_PI);
    world_.actors.push_back(a);
  }
}

}  // namespace sp::world_parts
