#include "simulator/world.hpp"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <memory>

#include "simulator/random.hpp"

namespace sp {
namespace {

using Vec3 = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;

Vec3f f3(const Vec3& v) { return v.cast<float>(); }

// Lateral layout of a road relative to its reference line (the ego lane centre for the route).
struct CrossSection {
  double road_lo = 0, road_hi = 0;    // paved surface, including parking lanes and shoulders
  double outer_lo = 0, outer_hi = 0;  // including sidewalks or verges
  bool sidewalk = false;              // raised sidewalk (else a verge slightly below the road)
  double parking_right = 0, parking_left = 0;  // parking lane centres (0: none)
  std::vector<double> dashed, solid;  // lane marking offsets
  double median_lo = 0, median_hi = 0;
  std::vector<double> opposite_lanes, same_lanes;  // lane centres (same excludes the ego lane)
};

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

// A road piece: its samples and cross-section. The route is segment 0; cross streets follow.
struct Segment {
  std::vector<PathSample> samples;
  CrossSection xs;
};

// Spatial index over all road samples: "is this point on some road (other than the one being built)?"
class RoadIndex {
 public:
  explicit RoadIndex(const std::vector<Segment>& segments) : segments_(segments) {
    for (std::size_t g = 0; g < segments.size(); ++g)
      for (std::size_t i = 0; i < segments[g].samples.size(); ++i) refs_.push_back({int(g), int(i)});
    tree_ = std::make_unique<Tree>(2, *this, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    tree_->buildIndex();
    for (const auto& s : segments) search_radius_ = std::max({search_radius_, -s.xs.outer_lo, s.xs.outer_hi});
    search_radius_ += 3.0;
  }

  // True when q lies within [lo + margin_lo, hi + margin_hi] laterally of a road sample, where the
  // band is the paved road (`outer` false) or road plus sidewalk (`outer` true). Samples of segment
  // `skip_segment` within `skip_s` of `s_self` are ignored (a strip never excludes itself).
  bool on_road(const Vec3& q, bool outer, double margin, int skip_segment = -1, double s_self = 0,
               double skip_s = 0) const {
    const double query[2] = {q.x(), q.y()};
    std::vector<std::pair<std::size_t, double>> hits;
    tree_->radiusSearch(query, search_radius_ * search_radius_, hits, nanoflann::SearchParams());
    for (const auto& h : hits) {
      const Ref& r = refs_[h.first];
      const Segment& seg = segments_[std::size_t(r.segment)];
      const PathSample& p = seg.samples[std::size_t(r.index)];
      if (r.segment == skip_segment && std::abs(p.s - s_self) < skip_s) continue;
      const Vec3 d = q - p.ground;
      const double lat = d.dot(p.left);
      const double lon = d.dot(p.tangent);
      const double lo = (outer ? seg.xs.outer_lo : seg.xs.road_lo) - margin;
      const double hi = (outer ? seg.xs.outer_hi : seg.xs.road_hi) + margin;
      const double half_step = 0.55 * (1.0 + std::abs(lat * p.curvature));
      if (lat >= lo && lat <= hi && std::abs(lon) <= half_step) return true;
    }
    return false;
  }

  // Nearest road sample (2-D) and the lateral / longitudinal offsets of q from it.
  struct Nearest {
    const PathSample* sample;
    const CrossSection* xs;
    double lateral, longitudinal, distance;
  };
  Nearest nearest(const Vec3& q) const {
    const double query[2] = {q.x(), q.y()};
    std::size_t idx = 0;
    double d2 = 0;
    tree_->knnSearch(query, 1, &idx, &d2);
    const Ref& r = refs_[idx];
    const Segment& seg = segments_[std::size_t(r.segment)];
    const PathSample& p = seg.samples[std::size_t(r.index)];
    const Vec3 d = q - p.ground;
    return {&p, &seg.xs, d.dot(p.left), d.dot(p.tangent), std::sqrt(d2)};
  }

  // nanoflann dataset adaptor
  std::size_t kdtree_get_point_count() const { return refs_.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const {
    const auto& p = segments_[std::size_t(refs_[i].segment)].samples[std::size_t(refs_[i].index)].ground;
    return dim == 0 ? p.x() : p.y();
  }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }

 private:
  struct Ref {
    int segment, index;
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, RoadIndex>, RoadIndex, 2, std::size_t>;
  const std::vector<Segment>& segments_;
  std::vector<Ref> refs_;
  std::unique_ptr<Tree> tree_;
  double search_radius_ = 0;
};

// Smooth 2-D value noise in [-1, 1] (terrain relief).
double value_noise(double x, double y, std::uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = std::int64_t(fx), iy = std::int64_t(fy);
  auto corner = [&](std::int64_t a, std::int64_t b) {
    return 2.0 * to_unit(hash_combine(seed, std::uint64_t(a) * 73856093ull ^ std::uint64_t(b) * 19349663ull)) - 1.0;
  };
  auto smooth = [](double t) { return t * t * (3 - 2 * t); };
  const double u = smooth(x - fx), v = smooth(y - fy);
  return (1 - v) * ((1 - u) * corner(ix, iy) + u * corner(ix + 1, iy)) +
         v * ((1 - u) * corner(ix, iy + 1) + u * corner(ix + 1, iy + 1));
}

class WorldBuilder {
 public:
  WorldBuilder(const Route& route, const WorldConfig& cfg, std::uint64_t seed)
      : route_(route), cfg_(cfg), seed_(seed), rng_(hash_combine(seed, 0x776f726c64ull)) {}

  World build() {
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

 private:
  // ---- road network -------------------------------------------------------------------------------------
  void make_segments() {
    Segment main;
    main.samples = route_.path.samples();
    main.xs = route_cross_section(cfg_);
    segments_.push_back(std::move(main));
    // Cross streets: at every grid crossing, stubs to both sides of the route, flat at the crossing.
    const CrossSection stub = stub_cross_section(cfg_);
    const CrossSection& xs = segments_[0].xs;
    for (double c : route_.intersections) {
      const PathSample p = route_.path.at(c);
      // The crossing centre lies on the route's road centre line.
      const Vec3 centre = p.ground + p.left * (0.5 * (xs.road_lo + xs.road_hi));
      for (int dir : {-1, +1}) {
        Segment s;
        s.xs = stub;
        const Vec3 t = p.left * double(dir);
        const double start = 0.5 * (xs.road_hi - xs.road_lo);
        for (double d = start; d <= start + kStubLength; d += 1.0) {
          PathSample q;
          q.s = d;
          q.ground = centre + t * d;
          q.tangent = t;
          q.up = Vec3::UnitZ();
          q.left = q.up.cross(t).normalized();
          s.samples.push_back(q);
        }
        // A stub that runs into another part of the route is cut there (the route covers that street).
        std::size_t keep = 0;
        while (keep < s.samples.size() && (keep < 3 || !index_free_of_route(s.samples[keep].ground, c))) ++keep;
        s.samples.resize(keep);
        if (s.samples.size() >= 5) segments_.push_back(std::move(s));
      }
    }
  }

  // Before the index exists: is `q` away from the route's road everywhere except near arc length c?
  bool index_free_of_route(const Vec3& q, double c) const {
    for (const auto& p : route_.path.samples()) {
      if (std::abs(p.s - c) < 40.0) continue;
      const Vec3 d = q - p.ground;
      if (std::abs(d.dot(p.tangent)) < 0.6 && d.dot(p.left) > segments_[0].xs.outer_lo - 2 &&
          d.dot(p.left) < segments_[0].xs.outer_hi + 2)
        return false;
    }
    return true;
  }

  Vec3 at(const PathSample& p, double lateral, double height) const {
    return p.ground + p.left * lateral + p.up * height;
  }

  // Road, markings, curbs and sidewalks (or verges) of one segment, quad by quad; strips that would cross
  // another road are left out, which opens the crossings.
  void build_road_surface(int g) {
    const Segment& seg = segments_[std::size_t(g)];
    const CrossSection& xs = seg.xs;
    const auto& S = seg.samples;
    MeshSet& M = world_.static_meshes;
    const float asphalt = float(rng_.uniform(0.33, 0.55));
    const float walk = float(rng_.uniform(0.45, 0.65));
    const double ch = cfg_.curb_height;
    // Road crown: the surface falls off from the centre line towards both edges (drainage), zero under
    // the reference line so that the sensor keeps its mount height; plus a gentle surface waviness.
    const double centre = 0.5 * (xs.road_lo + xs.road_hi);
    auto road_h = [&](const PathSample& p, double l) {
      return -cfg_.road_crown * (std::abs(l - centre) - std::abs(centre)) + 0.01 * value_noise(p.s / 6.0, l / 3.0, seed_ + 4);
    };
    auto road_pt = [&](const PathSample& p, double l, double above) { return f3(at(p, l, road_h(p, l) + above)); };
    for (std::size_t i = 0; i + 1 < S.size(); ++i) {
      const PathSample &a = S[i], &b = S[i + 1];
      const Vec3 mid = 0.5 * (a.ground + b.ground);
      // Road surface in lateral strips (the crown bends at their borders); patches vary in albedo.
      const int pieces = std::max(2, int((xs.road_hi - xs.road_lo) / 1.75));
      for (int k = 0; k < pieces; ++k) {
        const double l0 = xs.road_lo + (xs.road_hi - xs.road_lo) * k / pieces;
        const double l1 = xs.road_lo + (xs.road_hi - xs.road_lo) * (k + 1) / pieces;
        const float alb = asphalt * float(1.0 + 0.15 * value_noise(a.s * 0.1, k / 2, seed_));
        M.add_quad(Material::asphalt, road_pt(a, l0, 0), road_pt(b, l0, 0), road_pt(b, l1, 0), road_pt(a, l1, 0), alb);
      }
      // Markings: solid lines always, dashed 3 m on / 6 m off.
      const bool dash_on = std::fmod(std::fmod(a.s, 9.0) + 9.0, 9.0) < 3.0;
      auto marking = [&](double l) {
        constexpr double w = 0.075, h = 0.004;
        M.add_quad(Material::marking, road_pt(a, l - w, h), road_pt(b, l - w, h), road_pt(b, l + w, h), road_pt(a, l + w, h), 0.8f);
      };
      for (double m : xs.solid) marking(m);
      if (dash_on)
        for (double m : xs.dashed) marking(m);
      // Sides.
      for (int side : {-1, +1}) {
        const double edge = side < 0 ? xs.road_lo : xs.road_hi;
        const double outer = side < 0 ? xs.outer_lo : xs.outer_hi;
        const Vec3 probe = mid + a.left * (0.5 * (edge + outer));
        if (index_->on_road(probe, false, 0.2, g, a.s, 30.0)) continue;  // a crossing street is here
        const double ea = road_h(a, edge), eb = road_h(b, edge);
        if (xs.sidewalk) {
          M.add_quad(Material::curb, road_pt(a, edge, 0), road_pt(b, edge, 0), f3(at(b, edge, ch + eb)), f3(at(a, edge, ch + ea)), walk);
          M.add_quad(Material::sidewalk, f3(at(a, edge, ch + ea)), f3(at(b, edge, ch + eb)), f3(at(b, outer, ch + eb)),
                     f3(at(a, outer, ch + ea)), walk * float(1.0 + 0.05 * value_noise(a.s * 0.2, side, seed_ + 1)));
        } else {
          M.add_quad(Material::gravel, road_pt(a, edge, 0), road_pt(b, edge, 0), f3(at(b, outer, eb - 0.12)),
                     f3(at(a, outer, ea - 0.12)), float(0.5 + 0.1 * value_noise(a.s * 0.05, side, seed_ + 2)));
        }
      }
    }
  }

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
  Surface surface(const Vec3& q) const {
    const auto n = index_->nearest(q);
    const double lat = n.lateral;
    const double plane = n.sample->ground.z() + lat * n.sample->left.z() + n.longitudinal * n.sample->tangent.z();
    const bool along = std::abs(n.longitudinal) < 2.0;
    if (along && lat >= n.xs->road_lo && lat <= n.xs->road_hi) return {plane, plane - 0.35, plane};
    const double outer_h = n.xs->sidewalk ? cfg_.curb_height : -0.12;
    if (along && lat >= n.xs->outer_lo - 0.3 && lat <= n.xs->outer_hi + 0.3)
      return {plane, plane - 0.35, plane + outer_h};
    const double beyond = std::max(0.0, (lat < 0 ? n.xs->outer_lo - lat : lat - n.xs->outer_hi));
    const double ramp = std::clamp(beyond / 25.0, 0.0, 1.0);
    const double relief = cfg_.terrain_roughness * (0.7 * value_noise(q.x() / 45.0, q.y() / 45.0, seed_ + 7) +
                                                    0.3 * value_noise(q.x() / 11.0, q.y() / 11.0, seed_ + 8));
    const double h = plane + outer_h - 0.03 + relief * ramp * ramp + 0.02 * value_noise(q.x() / 2.0, q.y() / 2.0, seed_ + 9);
    return {plane, h, h};
  }
  double terrain_height(const Vec3& q) const { return surface(q).terrain; }

  void build_terrain() {
    constexpr double cell = 2.0, block = 20.0;
    const double reach = cfg_.corridor_width;
    // Blocks near any road sample.
    double xmin = 1e300, ymin = 1e300, xmax = -1e300, ymax = -1e300;
    for (const auto& s : segments_)
      for (const auto& p : s.samples) {
        xmin = std::min(xmin, p.ground.x()), xmax = std::max(xmax, p.ground.x());
        ymin = std::min(ymin, p.ground.y()), ymax = std::max(ymax, p.ground.y());
      }
    xmin -= reach + block, ymin -= reach + block, xmax += reach + block, ymax += reach + block;
    const int bx = int((xmax - xmin) / block) + 1, by = int((ymax - ymin) / block) + 1;
    std::vector<char> near(std::size_t(bx) * std::size_t(by), 0);
    const int r = int(std::ceil(reach / block));
    for (const auto& s : segments_)
      for (std::size_t i = 0; i < s.samples.size(); i += 4) {
        const int cx = int((s.samples[i].ground.x() - xmin) / block), cy = int((s.samples[i].ground.y() - ymin) / block);
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx) {
            const int x = cx + dx, y = cy + dy;
            if (x >= 0 && y >= 0 && x < bx && y < by && (dx * dx + dy * dy) * block * block <= (reach + block) * (reach + block))
              near[std::size_t(y) * std::size_t(bx) + std::size_t(x)] = 1;
          }
      }
    const int per = int(block / cell);
    MeshSet& M = world_.static_meshes;
    for (int by_i = 0; by_i < by; ++by_i)
      for (int bx_i = 0; bx_i < bx; ++bx_i) {
        if (!near[std::size_t(by_i) * std::size_t(bx) + std::size_t(bx_i)]) continue;
        std::vector<Vec3f> grid(std::size_t((per + 1) * (per + 1)));
        for (int j = 0; j <= per; ++j)
          for (int i = 0; i <= per; ++i) {
            const Vec3 q(xmin + bx_i * block + i * cell, ymin + by_i * block + j * cell, 0);
            grid[std::size_t(j * (per + 1) + i)] = Vec3f(float(q.x()), float(q.y()), float(terrain_height(q)));
          }
        for (int j = 0; j < per; ++j)
          for (int i = 0; i < per; ++i) {
            const Vec3f& a = grid[std::size_t(j * (per + 1) + i)];
            const Vec3f& b = grid[std::size_t(j * (per + 1) + i + 1)];
            const Vec3f& c = grid[std::size_t((j + 1) * (per + 1) + i + 1)];
            const Vec3f& d = grid[std::size_t((j + 1) * (per + 1) + i)];
            const float alb = float(0.42 + 0.2 * value_noise(a.x() / 7.0, a.y() / 7.0, seed_ + 3));
            M.add_quad(Material::grass, a, b, c, d, alb);
          }
      }
  }

  // ---- frontage: buildings, walls, fences, hedges, street furniture ------------------------------------------
  // True when no point of the rectangle lies within `margin` of a road band (road plus sidewalk / verge).
  bool footprint_free(const Vec3& centre, const Vec3& ax, const Vec3& ay, double hx, double hy,
                      double margin = 0.5) const {
    for (int i = -2; i <= 2; ++i)
      for (int j = -2; j <= 2; ++j) {
        const Vec3 q = centre + ax * (hx * i / 2.0) + ay * (hy * j / 2.0);
        if (index_->on_road(q, true, margin)) return false;
      }
    return true;
  }

  void build_frontage(int g, int side) {
    const Segment& seg = segments_[std::size_t(g)];
    if (seg.samples.size() < 5) return;
    const CrossSection& xs = seg.xs;
    const double s0 = seg.samples.front().s, s1 = seg.samples.back().s;
    const double outer = side < 0 ? -xs.outer_lo : xs.outer_hi;  // distance of the frontage line
    const double edge = side < 0 ? -xs.road_lo : xs.road_hi;
    auto sample_at = [&](double s) {
      const double u = std::clamp((s - s0), 0.0, s1 - s0);
      const auto i = std::min(std::size_t(u), seg.samples.size() - 2);
      const double f = u - double(i);
      PathSample p = seg.samples[i];
      p.ground += f * (seg.samples[i + 1].ground - seg.samples[i].ground);
      return p;
    };
    // Buildings and boundary structures fill slots along the frontage.
    double s = s0 + rng_.uniform(0, cfg_.building_gap_max);
    while (s < s1) {
      const double width = rng_.uniform(cfg_.building_width_min, cfg_.building_width_max);
      const double smid = s + 0.5 * width;
      if (smid > s1) break;
      if (rng_.chance(cfg_.building_density)) {
        // Sections of one block differ in setback and height, like adjoining houses on a street.
        const int sections = rng_.uniform_int(1, cfg_.building_sections_max);
        const double setback = rng_.uniform(cfg_.building_setback_min, cfg_.building_setback_max);
        for (int k = 0; k < sections; ++k) {
          const double w = width / sections;
          const double jitter = k == 0 ? 0.0 : rng_.uniform(-0.8, 0.8);
          add_building(sample_at(s + (k + 0.5) * w), side, outer + std::max(0.3, setback + jitter), w * 0.999);
        }
      }
      s += width + rng_.uniform(cfg_.building_gap_min, cfg_.building_gap_max);
    }
    // Boundary structures and furniture as Poisson processes along the side.
    auto scatter = [&](double per_100m, auto&& place) {
      if (per_100m <= 0) return;
      for (double t = s0 + rng_.exponential(per_100m / 100.0); t < s1; t += rng_.exponential(per_100m / 100.0))
        place(sample_at(t));
    };
    const double furniture = xs.sidewalk ? edge + 0.5 : edge + 0.6 * (outer - edge);
    scatter(cfg_.walls_per_100m, [&](const PathSample& p) { add_wall(p, side, outer + 0.3, Material::concrete); });
    scatter(cfg_.fences_per_100m, [&](const PathSample& p) { add_fence(p, side, outer + 0.2); });
    scatter(cfg_.hedges_per_100m, [&](const PathSample& p) { add_hedge(p, side, outer + 0.8); });
    scatter(cfg_.poles_per_100m, [&](const PathSample& p) { add_pole(p, side, furniture); });
    scatter(cfg_.cross_fences_per_100m, [&](const PathSample& p) { add_cross_fence(p, side, outer + rng_.uniform(0.5, 3.0)); });
    scatter(cfg_.bushes_per_100m, [&](const PathSample& p) { add_bush(p, side, outer + rng_.uniform(0.5, 12.0)); });
    scatter(cfg_.clutter_per_100m, [&](const PathSample& p) {
      add_clutter(p, side, xs.sidewalk ? edge + rng_.uniform(0.4, outer - edge - 0.3) : outer + rng_.uniform(0.2, 2.0));
    });
    scatter(cfg_.signs_per_100m, [&](const PathSample& p) { add_sign(p, side, furniture + 0.2); });
    scatter(cfg_.trees_per_100m, [&](const PathSample& p) {
      const double lat = xs.sidewalk ? edge + 0.5 * (outer - edge) + rng_.uniform(-0.3, 0.3)
                                     : outer + rng_.uniform(1.0, 8.0);
      add_tree(p, side, lat);
    });
    scatter(cfg_.noise_barriers_per_100m, [&](const PathSample& p) {
      const double len = rng_.uniform(40, 160);
      add_sweep_along(g, p.s, p.s + len, side * (outer + 0.5), {{-0.15f, -0.4f}, {-0.15f, 3.8f}, {0.15f, 3.8f}, {0.15f, -0.4f}},
                      Material::concrete, float(rng_.uniform(0.3, 0.5)));
    });
  }

  Eigen::Matrix3f upright_frame(const PathSample& p, int side) const {
    // Box axes: x along the road, y away from it, z world up.
    Vec3 t = p.tangent;
    t.z() = 0;
    t.normalize();
    const Vec3 y = Vec3::UnitZ().cross(t) * double(side);
    Eigen::Matrix3f R;
    R.col(0) = f3(t);
    R.col(1) = f3(y);
    R.col(2) = Vec3f::UnitZ();
    if (R.determinant() < 0) R.col(0) = -R.col(0);
    return R;
  }

  double ground_z(const Vec3& q) const { return surface(q).ground; }

  void add_building(const PathSample& p, int side, double front, double width) {
    const double depth = rng_.uniform(cfg_.building_depth_min, cfg_.building_depth_max);
    const double height = rng_.uniform(cfg_.building_height_min, cfg_.building_height_max);
    const Eigen::Matrix3f R = upright_frame(p, side);
    const Vec3 ax = R.col(0).cast<double>(), ay = R.col(1).cast<double>();
    const Vec3 front_mid = p.ground + p.left * (side * front);
    Vec3 centre = front_mid + ay * (0.5 * depth);
    if (!footprint_free(centre, ax, ay, 0.5 * width, 0.5 * depth)) return;
    // Sit on the lowest ground under the footprint, buried a little.
    double zmin = 1e300;
    for (int i = -1; i <= 1; i += 2)
      for (int j = -1; j <= 1; j += 2) zmin = std::min(zmin, ground_z(centre + ax * (0.5 * width * i) + ay * (0.5 * depth * j)));
    const double base = zmin - 0.5;
    const double top = ground_z(front_mid) + height;
    MeshSet& M = world_.static_meshes;
    const float alb = float(rng_.uniform(0.1, 0.6));
    // Facade plane at `front`; the body starts 0.8 m behind it so that windows show depth.
    constexpr double kInset = 0.8, kRelief = 0.25;
    const Vec3 body_c = front_mid + ay * (kInset + 0.5 * (depth - kInset));
    M.add_box(Material::wall, f3(Vec3(body_c.x(), body_c.y(), 0.5 * (base + top))), R,
              Vec3f(float(0.5 * width), float(0.5 * (depth - kInset)), float(0.5 * (top - base))), alb);
    // Pilasters between window bays and floor bands, flush with the facade plane.
    const double bay = rng_.uniform(2.8, 4.5), floor_h = rng_.uniform(2.8, 3.4);
    const int bays = std::max(1, int(width / bay));
    const double bay_w = width / bays;
    const double pil_w = rng_.uniform(0.3, 0.7);
    const Vec3 facade_c = front_mid + ay * (0.5 * kInset);
    for (int k = 0; k <= bays; ++k) {
      const Vec3 c = facade_c + ax * (-0.5 * width + k * bay_w);
      M.add_box(Material::wall, f3(Vec3(c.x(), c.y(), 0.5 * (base + top))), R,
                Vec3f(float(0.5 * pil_w), float(0.5 * kInset), float(0.5 * (top - base))), alb);
    }
    const double gz = ground_z(front_mid);
    for (double z = gz; z < top - 0.5; z += floor_h) {
      const double band_h = z == gz ? 0.9 : rng_.uniform(0.5, 0.9);  // plinth, then sill bands
      M.add_box(Material::wall, f3(Vec3(facade_c.x(), facade_c.y(), z + 0.5 * band_h - (z == gz ? 0.4 : 0.0))), R,
                Vec3f(float(0.5 * width), float(0.5 * kInset), float(0.5 * band_h + (z == gz ? 0.4 : 0))),
                alb);
      // Window panes recessed behind the facade plane.
      const double wz0 = z + band_h, wz1 = std::min(z + floor_h, top);
      for (int k = 0; k < bays; ++k) {
        const Vec3 c = front_mid + ax * (-0.5 * width + (k + 0.5) * bay_w) + ay * (kInset - kRelief);
        const Vec3 hx = ax * (0.5 * (bay_w - pil_w));
        const Vec3 lo = c - hx, hi = c + hx;
        M.add_quad(Material::glass, f3(Vec3(lo.x(), lo.y(), wz0)), f3(Vec3(hi.x(), hi.y(), wz0)),
                   f3(Vec3(hi.x(), hi.y(), wz1)), f3(Vec3(lo.x(), lo.y(), wz1)), 0.12f);
      }
      if (z > gz && rng_.chance(cfg_.balcony_probability)) {
        const int k = rng_.uniform_int(0, bays - 1);
        const Vec3 c = front_mid + ax * (-0.5 * width + (k + 0.5) * bay_w) - ay * 0.6;
        M.add_box(Material::concrete, f3(Vec3(c.x(), c.y(), z + 0.55)), R,
                  Vec3f(float(0.5 * bay_w * 0.9), 0.6f, 0.55f), alb * 0.9f);
      }
    }
    // Parapet on the roof edge.
    const Vec3 c = facade_c;
    M.add_box(Material::wall, f3(Vec3(c.x(), c.y(), top + 0.5)), R, Vec3f(float(0.5 * width + 0.1), float(0.5 * kInset + 0.1), 0.5f), alb);
  }

  void add_wall(const PathSample& p, int side, double lateral, Material m) {
    const double len = rng_.uniform(5, 30), h = rng_.uniform(0.8, 2.6);
    const Eigen::Matrix3f R = upright_frame(p, side);
    const Vec3 c = p.ground + p.left * (side * lateral) + R.col(0).cast<double>() * (0.5 * len);
    if (!footprint_free(c, R.col(0).cast<double>(), R.col(1).cast<double>(), 0.5 * len, 0.15, -0.1)) return;
    const double z = ground_z(c);
    world_.static_meshes.add_box(m, f3(Vec3(c.x(), c.y(), z + 0.5 * h - 0.2)), R, Vec3f(float(0.5 * len), 0.15f, float(0.5 * h + 0.2)),
                                 float(rng_.uniform(0.25, 0.55)));
  }

  void add_fence(const PathSample& p, int side, double lateral) {
    const double len = rng_.uniform(8, 40), h = rng_.uniform(1.0, 2.0);
    const Eigen::Matrix3f R = upright_frame(p, side);
    const Vec3 ax = R.col(0).cast<double>();
    const Vec3 start = p.ground + p.left * (side * lateral);
    if (!footprint_free(start + ax * (0.5 * len), ax, R.col(1).cast<double>(), 0.5 * len, 0.05, -0.1)) return;
    const float alb = float(rng_.uniform(0.25, 0.5));
    for (double d = 0; d <= len; d += 2.5) {  // posts
      const Vec3 q = start + ax * d;
      const double z = ground_z(q);
      world_.static_meshes.add_box(Material::metal, f3(Vec3(q.x(), q.y(), z + 0.5 * h - 0.1)), R, Vec3f(0.04f, 0.04f, float(0.5 * h + 0.1)), alb);
    }
    const Vec3 mid = start + ax * (0.5 * len);
    const double z = ground_z(mid);
    world_.static_meshes.add_box(Material::fence, f3(Vec3(mid.x(), mid.y(), z + 0.5 * h)), R, Vec3f(float(0.5 * len), 0.02f, float(0.5 * h - 0.05)), alb);
  }

  void add_hedge(const PathSample& p, int side, double lateral) {
    const double len = rng_.uniform(4, 20);
    const Eigen::Matrix3f R = upright_frame(p, side);
    const Vec3 ax = R.col(0).cast<double>();
    const Vec3 start = p.ground + p.left * (side * lateral);
    if (!footprint_free(start + ax * (0.5 * len), ax, R.col(1).cast<double>(), 0.5 * len, 0.6, -0.1)) return;
    const double h = rng_.uniform(0.8, 2.0);
    for (double d = 0; d < len; d += 1.2) {
      const Vec3 q = start + ax * d;
      world_.static_meshes.add_blob(Material::foliage, f3(Vec3(q.x(), q.y(), ground_z(q) + 0.5 * h)),
                                    Vec3f(0.9f, 0.6f, float(0.5 * h)), 0.25f, rng_, float(rng_.uniform(0.3, 0.5)));
    }
  }

  void add_bush(const PathSample& p, int side, double lateral) {
    const Vec3 q = p.ground + p.left * (side * lateral);
    if (index_->on_road(q, true, 0.0)) return;
    const double r = rng_.uniform(0.4, 1.4);
    const int blobs = rng_.uniform_int(1, 3);
    for (int b = 0; b < blobs; ++b) {
      const Vec3 off(rng_.uniform(-r, r), rng_.uniform(-r, r), 0);
      const Vec3 c = q + off;
      world_.static_meshes.add_blob(Material::foliage, f3(Vec3(c.x(), c.y(), ground_z(c) + 0.6 * r)),
                                    Vec3f(float(r), float(r * rng_.uniform(0.7, 1.3)), float(r * rng_.uniform(0.6, 1.0))),
                                    0.35f, rng_, float(rng_.uniform(0.15, 0.45)));
    }
  }

  // Small street objects: a waste bin, a bollard or a standing pedestrian.
  void add_clutter(const PathSample& p, int side, double lateral) {
    const Vec3 q = p.ground + p.left * (side * lateral);
    if (index_->on_road(q, false, 0.2)) return;
    const double z = ground_z(q);
    MeshSet& M = world_.static_meshes;
    const Eigen::Matrix3f R = upright_frame(p, side) * Eigen::AngleAxisf(float(rng_.uniform(0, 2 * M_PI)), Vec3f::UnitZ()).toRotationMatrix();
    switch (rng_.uniform_int(0, 2)) {
      case 0:
        M.add_box(Material::concrete, f3(Vec3(q.x(), q.y(), z + 0.5)), R, Vec3f(0.3f, 0.3f, 0.55f), float(rng_.uniform(0.1, 0.5)));
        break;
      case 1:
        M.add_cylinder(Material::metal, f3(Vec3(q.x(), q.y(), z - 0.1)), Vec3f::UnitZ(), 0.09f, 1.0f, 8, float(rng_.uniform(0.2, 0.6)));
        break;
      default: {  // legs, torso, head
        const float h = float(rng_.uniform(1.55, 1.9));
        const float alb = float(rng_.uniform(0.1, 0.5));
        M.add_box(Material::concrete, f3(Vec3(q.x(), q.y(), z + 0.22 * h)), R, Vec3f(0.12f, 0.17f, 0.22f * h), alb);
        M.add_blob(Material::vehicle_body, f3(Vec3(q.x(), q.y(), z + 0.62 * h)), Vec3f(0.15f, 0.24f, 0.2f * h), 0.1f, rng_, alb);
        M.add_blob(Material::bark, f3(Vec3(q.x(), q.y(), z + 0.92 * h)), Vec3f(0.1f, 0.1f, 0.12f), 0.05f, rng_, 0.3f);
      }
    }
  }

  void add_pole(const PathSample& p, int side, double lateral) {
    const Vec3 q = p.ground + p.left * (side * lateral);
    if (index_->on_road(q, false, 0.3)) return;
    const double h = rng_.uniform(6, 10), r = rng_.uniform(0.08, 0.16);
    const double z = ground_z(q);
    MeshSet& M = world_.static_meshes;
    const float alb = float(rng_.uniform(0.25, 0.5));
    M.add_cylinder(Material::metal, f3(Vec3(q.x(), q.y(), z - 0.2)), Vec3f::UnitZ(), float(r), float(h + 0.2), 8, alb);
    // Lamp arm reaching over the road.
    const Vec3 inward = -p.left * double(side);
    const double arm = rng_.uniform(1.0, 2.5);
    const Vec3 a = Vec3(q.x(), q.y(), z + h - 0.2) + inward * (0.5 * arm);
    Eigen::Matrix3f R = upright_frame(p, side);
    M.add_box(Material::metal, f3(a), R, Vec3f(0.05f, float(0.5 * arm), 0.05f), alb);
    M.add_box(Material::metal, f3(a + inward * (0.5 * arm) - Vec3(0, 0, 0.1)), R, Vec3f(0.25f, 0.3f, 0.08f), alb);
  }

  void add_sign(const PathSample& p, int side, double lateral) {
    const Vec3 q = p.ground + p.left * (side * lateral);
    if (index_->on_road(q, false, 0.3)) return;
    const double h = rng_.uniform(2.0, 3.0), z = ground_z(q);
    MeshSet& M = world_.static_meshes;
    M.add_cylinder(Material::metal, f3(Vec3(q.x(), q.y(), z - 0.2)), Vec3f::UnitZ(), 0.04f, float(h + 0.2), 6, 0.4f);
    Eigen::Matrix3f R = upright_frame(p, side);
    const double size = rng_.uniform(0.5, 0.9);
    // The plate faces the traffic: thin along the road direction.
    M.add_box(Material::sign, f3(Vec3(q.x(), q.y(), z + h + 0.5 * size - 0.1)), R,
              Vec3f(0.02f, float(0.5 * size), float(0.5 * size)), float(rng_.uniform(0.75, 0.98)));
  }

  void add_tree(const PathSample& p, int side, double lateral) {
    const Vec3 q = p.ground + p.left * (side * lateral);
    add_tree_at(q);
  }

  void add_tree_at(const Vec3& q) {
    if (index_->on_road(q, false, 0.5)) return;
    const double trunk_h = rng_.uniform(1.8, 4.0), r = rng_.uniform(0.12, 0.3);
    const double z = ground_z(q);
    MeshSet& M = world_.static_meshes;
    M.add_cylinder(Material::bark, f3(Vec3(q.x(), q.y(), z - 0.2)), Vec3f::UnitZ(), float(r), float(trunk_h + 0.8), 7,
                   float(rng_.uniform(0.25, 0.4)));
    const double crown = rng_.uniform(1.5, 4.0);
    const int blobs = rng_.uniform_int(1, 3);
    const float alb = float(rng_.uniform(0.18, 0.45));
    for (int b = 0; b < blobs; ++b) {
      const Vec3 off(rng_.uniform(-0.5, 0.5) * crown, rng_.uniform(-0.5, 0.5) * crown, rng_.uniform(0.2, 0.9) * crown);
      const double rr = crown * rng_.uniform(0.6, 1.0);
      M.add_blob(Material::foliage, f3(Vec3(q.x(), q.y(), z + trunk_h + 0.6 * crown) + off),
                 Vec3f(float(rr), float(rr * rng_.uniform(0.8, 1.2)), float(rr * rng_.uniform(0.7, 1.1))), 0.3f, rng_, alb);
    }
  }

  // Swept profile (lateral, height) along segment g between arc lengths s_a and s_b at offset `lateral`.
  void add_sweep_along(int g, double s_a, double s_b, double lateral, const std::vector<Eigen::Vector2f>& profile,
                       Material m, float albedo) {
    const Segment& seg = segments_[std::size_t(g)];
    std::vector<Vec3f> path, lat;
    for (const auto& p : seg.samples) {
      if (p.s < s_a || p.s > s_b) continue;
      const Vec3 q = at(p, lateral, 0);
      if (index_->on_road(q, false, 0.3, g, p.s, 30.0)) {  // interrupted by a crossing
        if (path.size() >= 2) world_.static_meshes.add_sweep(m, path, lat, profile, albedo);
        path.clear(), lat.clear();
        continue;
      }
      path.push_back(f3(q));
      lat.push_back(f3(p.left));
    }
    if (path.size() >= 2) world_.static_meshes.add_sweep(m, path, lat, profile, albedo);
  }

  // Guard rails (posts + W-beam) and the median barrier along the route.
  void build_linear_features() {
    const Segment& route = segments_[0];
    const CrossSection& xs = route.xs;
    const double s0 = route.samples.front().s, s1 = route.samples.back().s;
    if (cfg_.guard_rails) {
      for (int side : {-1, +1}) {
        const double lat = side < 0 ? xs.road_lo - 0.4 : xs.road_hi + 0.4;
        add_sweep_along(0, s0, s1, lat, {{-0.05f, 0.45f}, {-0.05f, 0.8f}, {0.05f, 0.8f}, {0.05f, 0.45f}}, Material::metal, 0.5f);
        for (const auto& p : route.samples) {
          if (std::fmod(std::abs(p.s), 2.0) >= 1.0) continue;  // a post every 2 m
          const Vec3 q = at(p, lat, 0);
          world_.static_meshes.add_box(Material::metal, f3(q + Vec3(0, 0, 0.3)), upright_frame(p, side),
                                       Vec3f(0.05f, 0.07f, 0.5f), 0.4f);
        }
      }
    }
    auto scatter_route = [&](double per_km, auto&& place) {
      if (per_km <= 0) return;
      for (double t = s0 + rng_.exponential(per_km / 1000.0); t < s1; t += rng_.exponential(per_km / 1000.0))
        place(route_.path.at(t));
    };
    scatter_route(cfg_.gantries_per_km, [&](const PathSample& p) { add_gantry(p, xs); });
    scatter_route(cfg_.overpasses_per_km, [&](const PathSample& p) { add_overpass(p, xs); });
    if (cfg_.median_barrier && xs.median_hi > xs.median_lo) {
      const double lat = 0.5 * (xs.median_lo + xs.median_hi);
      add_sweep_along(0, s0, s1, lat, {{-0.35f, -0.1f}, {-0.12f, 0.85f}, {0.12f, 0.85f}, {0.35f, -0.1f}}, Material::concrete, 0.45f);
    }
  }

  // Box with axes along the road (x), across it (y) and up (z), centred laterally at `lateral`.
  void add_road_box(Material m, const PathSample& p, double lateral, double z_mid, const Vec3f& half, float albedo) {
    Eigen::Matrix3f R;
    Vec3 t = p.tangent;
    t.z() = 0;
    t.normalize();
    R.col(0) = f3(t);
    R.col(1) = f3(Vec3::UnitZ().cross(t));
    R.col(2) = Vec3f::UnitZ();
    const Vec3 c = p.ground + p.left * lateral;
    world_.static_meshes.add_box(m, f3(Vec3(c.x(), c.y(), z_mid)), R, half, albedo);
  }

  // Overhead sign gantry: two posts beside the road, a beam across it and panels facing the traffic.
  void add_gantry(const PathSample& p, const CrossSection& xs) {
    const double lo = xs.road_lo - 1.2, hi = xs.road_hi + 1.2, z0 = p.ground.z();
    for (double lat : {lo, hi}) {
      const Vec3 q = p.ground + p.left * lat;
      world_.static_meshes.add_cylinder(Material::metal, f3(Vec3(q.x(), q.y(), ground_z(q) - 0.3)), Vec3f::UnitZ(), 0.25f,
                                        float(z0 + 7.6 - ground_z(q)), 10, 0.45f);
    }
    add_road_box(Material::metal, p, 0.5 * (lo + hi), z0 + 7.2, Vec3f(0.3f, float(0.5 * (hi - lo)), 0.3f), 0.45f);
    const int panels = std::max(1, int((hi - lo) / 5.0));
    for (int k = 0; k < panels; ++k)
      if (rng_.chance(0.7))
        add_road_box(Material::sign, p, lo + (k + 0.5) * (hi - lo) / panels, z0 + 5.9,
                     Vec3f(0.05f, float(rng_.uniform(1.2, 2.0)), float(rng_.uniform(0.6, 1.0))), float(rng_.uniform(0.6, 0.9)));
  }

  // A bridge across the road: deck and abutment walls, faces perpendicular to the direction of travel.
  void add_overpass(const PathSample& p, const CrossSection& xs) {
    const double width = rng_.uniform(8, 16), clearance = rng_.uniform(5.0, 6.5), z0 = p.ground.z();
    const double lo = xs.outer_lo - 4.0, hi = xs.outer_hi + 4.0;
    const float alb = float(rng_.uniform(0.3, 0.55));
    add_road_box(Material::concrete, p, 0.5 * (lo + hi), z0 + clearance + 0.7, Vec3f(float(0.5 * width), float(0.5 * (hi - lo) + 20), 0.7f), alb);
    add_road_box(Material::concrete, p, 0.5 * (lo + hi), z0 + clearance + 1.8, Vec3f(float(0.5 * width), float(0.5 * (hi - lo) + 20), 0.15f), alb);
    for (double lat : {lo - 0.8, hi + 0.8})
      add_road_box(Material::concrete, p, lat, z0 + 0.5 * clearance - 0.5, Vec3f(float(0.5 * width), 0.8f, float(0.5 * clearance + 0.5)), alb);
  }

  // A field or property boundary running away from the road: posts and a mesh or rail.
  void add_cross_fence(const PathSample& p, int side, double start) {
    const double len = rng_.uniform(8, 40), h = rng_.uniform(1.0, 1.6);
    const Eigen::Matrix3f R0 = upright_frame(p, side);
    const Vec3 away = R0.col(1).cast<double>(), along = R0.col(0).cast<double>();
    Eigen::Matrix3f R;  // x away from the road
    R.col(0) = f3(away);
    R.col(1) = f3(Vec3::UnitZ().cross(away));
    R.col(2) = Vec3f::UnitZ();
    const Vec3 base = p.ground + p.left * (side * start);
    if (!footprint_free(base + away * (0.5 * len), away, along, 0.5 * len, 0.05, -0.1)) return;
    const float alb = float(rng_.uniform(0.25, 0.5));
    for (double d = 0; d <= len; d += 2.5) {
      const Vec3 q = base + away * d;
      world_.static_meshes.add_box(Material::bark, f3(Vec3(q.x(), q.y(), ground_z(q) + 0.5 * h - 0.1)), R,
                                   Vec3f(0.06f, 0.06f, float(0.5 * h + 0.1)), alb);
    }
    const Vec3 mid = base + away * (0.5 * len);
    world_.static_meshes.add_box(Material::fence, f3(Vec3(mid.x(), mid.y(), ground_z(mid) + 0.5 * h)), R,
                                 Vec3f(float(0.5 * len), 0.02f, float(0.5 * h - 0.05)), alb);
  }

  void build_parked_cars() {
    const Segment& route = segments_[0];
    const CrossSection& xs = route.xs;
    if (cfg_.parked_cars_per_100m <= 0) return;
    for (double lane : {xs.parking_right, xs.parking_left}) {
      if (lane == 0) continue;
      const double s0 = route.samples.front().s, s1 = route.samples.back().s;
      for (double s = s0 + rng_.exponential(cfg_.parked_cars_per_100m / 100.0); s < s1;
           s += 5.0 + rng_.exponential(cfg_.parked_cars_per_100m / 100.0)) {
        const PathSample p = route_.path.at(s);
        const Vec3 q = p.ground + p.left * lane;
        if (index_->on_road(q, true, 4.0, 0, s, 30.0)) continue;  // keep crossings clear
        const int kind = rng_.chance(0.8) ? rng_.uniform_int(0, 1) : 2;
        Pose T = vehicle_pose_on_road(p, lane + rng_.uniform(-0.2, 0.2), rng_.uniform(-0.05, 0.05) + (lane > 0 && rng_.chance(0.5) ? M_PI : 0.0));
        add_vehicle(world_.static_meshes, T, kind, float(rng_.uniform(0.08, 0.7)), rng_);
      }
    }
  }

  // Country profiles: woods and tree rows beyond the verge.
  void build_forest() {
    if (cfg_.forest_density <= 0) return;
    const Segment& route = segments_[0];
    const CrossSection& xs = route.xs;
    const double s0 = route.samples.front().s, s1 = route.samples.back().s;
    for (int side : {-1, +1}) {
      double s = s0;
      while (s < s1) {
        const double patch = rng_.uniform(30, 200);
        if (rng_.chance(0.5)) {
          const double near_edge = (side < 0 ? -xs.outer_lo : xs.outer_hi) + rng_.uniform(3, 15);
          const double far_edge = near_edge + rng_.uniform(15, 50);
          const int count = int(cfg_.forest_density * patch * (far_edge - near_edge) / 100.0);
          for (int k = 0; k < count; ++k) {
            const PathSample p = route_.path.at(s + rng_.uniform(0, patch));
            add_tree_at(p.ground + p.left * (side * rng_.uniform(near_edge, far_edge)));
          }
        }
        s += patch + rng_.uniform(20, 150);
      }
    }
  }

  // ---- traffic -------------------------------------------------------------------------------------------
  void build_prototypes() {
    for (int kind = 0; kind < kVehicleKinds; ++kind) {
      MeshSet m;
      add_vehicle(m, Pose::Identity(), kind, 1.0f, rng_);
      world_.prototypes.push_back(std::move(m));
    }
  }

  void build_actors() {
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

  static constexpr double kStubLength = 45.0;
  const Route& route_;
  const WorldConfig& cfg_;
  std::uint64_t seed_;
  Rng rng_;
  std::vector<Segment> segments_;
  std::unique_ptr<RoadIndex> index_;
  World world_;
};

}  // namespace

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
