#pragma once
// The world builder of build_world (simulator/world.hpp), one class whose parts live in one file each: the
// road network (world_roads.cpp), terrain and forests (world_terrain.cpp), frontage and street furniture
// (world_props.cpp), traffic (world_traffic.cpp). They share one random stream, drawn in build()'s order.
#include <cstdint>
#include <memory>
#include <vector>

#include "simulator/random.hpp"
#include "simulator/road_network.hpp"
#include "simulator/world.hpp"

namespace sp::world_parts {

// Smooth 2-D value noise in [-1, 1] (terrain relief).
double value_noise(double x, double y, std::uint64_t seed);

class WorldBuilder {
 public:
  WorldBuilder(const Route& route, const WorldConfig& cfg, std::uint64_t seed)
      : route_(route), cfg_(cfg), seed_(seed), rng_(hash_combine(seed, 0x776f726c64ull)) {}

  World build();

 private:
  // ---- road network -------------------------------------------------------------------------------------
  void make_segments();

  // Before the index exists: is `q` away from the route's road everywhere except near arc length c?
  bool index_free_of_route(const Vec3& q, double c) const;

  Vec3 at(const PathSample& p, double lateral, double height) const {
    return p.ground + p.left * lateral + p.up * height;
  }

  // Road, markings, curbs and sidewalks (or verges) of one segment, quad by quad; strips that would cross
  // another road are left out, which opens the crossings.
  void build_road_surface(int g);

  // ---- terrain --------------------------------------------------------------------------------------------
  // A height field over the corridor. Vertices under a road or sidewalk sink below it (so the road hides
  // them and no hole opens at its edges); beyond, the ground rises into relief with distance from the road.
  // Surface height at q: the road frame's height (grade and bank included) plus the cross-section step
  // (road 0, sidewalk +curb, verge below the road) inside a road band; terrain relief outside.
  struct Surface {
    double road_plane;  // height of the nearest road frame extended to q
    double terrain;     // mesh vertex height (sunk under roads)
    double ground;      // where an object standing at q touches down
  };
  Surface surface(const Vec3& q) const;
  double terrain_height(const Vec3& q) const { return surface(q).terrain; }

  void build_terrain();

  // ---- frontage: buildings, walls, fences, hedges, street furniture ------------------------------------------
  // True when no point of the rectangle lies within `margin` of a road band (road plus sidewalk / verge).
  bool footprint_free(const Vec3& centre, const Vec3& ax, const Vec3& ay, double hx, double hy,
                      double margin = 0.5) const;

  void build_frontage(int g, int side);

  Eigen::Matrix3f upright_frame(const PathSample& p, int side) const;

  double ground_z(const Vec3& q) const { return surface(q).ground; }

  void add_building(const PathSample& p, int side, double front, double width);

  void add_wall(const PathSample& p, int side, double lateral, Material m);

  void add_fence(const PathSample& p, int side, double lateral);

  void add_hedge(const PathSample& p, int side, double lateral);

  void add_bush(const PathSample& p, int side, double lateral);

  // Small street objects: a waste bin, a bollard or a standing pedestrian.
  void add_clutter(const PathSample& p, int side, double lateral);

  void add_pole(const PathSample& p, int side, double lateral);

  void add_sign(const PathSample& p, int side, double lateral);

  void add_tree(const PathSample& p, int side, double lateral);

  void add_tree_at(const Vec3& q);

  // Swept profile (lateral, height) along segment g between arc lengths s_a and s_b at offset `lateral`.
  void add_sweep_along(int g, double s_a, double s_b, double lateral, const std::vector<Eigen::Vector2f>& profile,
                       Material m, float albedo);

  // Guard rails (posts + W-beam) and the median barrier along the route.
  void build_linear_features();

  // Box with axes along the road (x), across it (y) and up (z), centred laterally at `lateral`.
  void add_road_box(Material m, const PathSample& p, double lateral, double z_mid, const Vec3f& half, float albedo);

  // Overhead sign gantry: two posts beside the road, a beam across it and panels facing the traffic.
  void add_gantry(const PathSample& p, const CrossSection& xs);

  // A bridge across the road: deck and abutment walls, faces perpendicular to the direction of travel.
  void add_overpass(const PathSample& p, const CrossSection& xs);

  // A field or property boundary running away from the road: posts and a mesh or rail.
  void add_cross_fence(const PathSample& p, int side, double start);

  void build_parked_cars();

  // Country profiles: woods and tree rows beyond the verge.
  void build_forest();

  // ---- traffic -------------------------------------------------------------------------------------------
  void build_prototypes();

  void build_actors();

  static constexpr double kStubLength = 45.0;
  const Route& route_;
  const WorldConfig& cfg_;
  std::uint64_t seed_;
  Rng rng_;
  std::vector<Segment> segments_;
  std::unique_ptr<RoadIndex> index_;
  World world_;
};

}  // namespace sp::world_parts
