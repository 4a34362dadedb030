#include "simulator/road_network.hpp"

namespace sp::world_parts {

CrossSection route_cross_section(const WorldConfig& w) {
  CrossSection c;
  const double L = w.lane_width;
  const double same_lo = -(0.5 + w.ego_lane) * L;
  const double same_hi = same_lo + w.lanes_same * L;
  c.median_lo = same_hi;
  c.median_hi = same_hi + w.median_width;
  const double opp_hi = c.median_hi + w.lanes_opposite * L;
  for (int i = 0; i < w.lanes_same; ++i)
    if (i != w.ego_lane) c.same_lanes.push_back(same_lo + (i + 0.5) * L);
  for (int i = 0; i < w.lanes_opposite; ++i) c.opposite_lanes.push_back(c.median_hi + (i + 0.5) * L);
  for (int i = 1; i < w.lanes_same; ++i) c.dashed.push_back(same_lo + i * L);
  for (int i = 1; i < w.lanes_opposite; ++i) c.dashed.push_back(c.median_hi + i * L);
  if (w.median_width > 0) {
    c.solid.push_back(same_hi - 0.2);
    c.solid.push_back(c.median_hi + 0.2);
  } else if (w.lanes_opposite > 0) {
    (w.lanes_same + w.lanes_opposite > 2 ? c.solid : c.dashed).push_back(same_hi);
  }
  c.solid.push_back(same_lo + 0.15);
  if (w.lanes_opposite > 0) c.solid.push_back(opp_hi - 0.15);
  double lo = same_lo, hi = w.lanes_opposite > 0 ? opp_hi : same_hi;
  if (w.parking_width > 0) {
    c.parking_right = lo - 0.5 * w.parking_width;
    lo -= w.parking_width;
    if (w.lanes_opposite > 0) {
      c.parking_left = hi + 0.5 * w.parking_width;
      hi += w.parking_width;
    }
  }
  c.road_lo = lo - w.shoulder_width;
  c.road_hi = hi + w.shoulder_width;
  c.sidewalk = w.sidewalk_width > 0;
  const double side = c.sidewalk ? w.sidewalk_width : w.verge_width;
  c.outer_lo = c.road_lo - side;
  c.outer_hi = c.road_hi + side;
  return c;
}

// A cross street stub at a grid crossing: symmetric, 2 lanes, sidewalks like the route's.
CrossSection stub_cross_section(const WorldConfig& w) {
  CrossSection c;
  const double half = w.lane_width + (w.parking_width > 0 ? w.parking_width : 0.0);
  c.road_lo = -half, c.road_hi = half;
  c.sidewalk = w.sidewalk_width > 0;
  const double side = c.sidewalk ? w.sidewalk_width : w.verge_width;
  c.outer_lo = -half - side, c.outer_hi = half + side;
  c.dashed.push_back(0.0);
  return c;
}


}  // namespace sp::world_parts
