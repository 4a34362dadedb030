// The road network: segments (the route and its cross streets), road surfaces with markings, curbs and
// sidewalks or verges, guard rails, median barriers, gantries and overpasses.
#include "simulator/world_builder.hpp"

namespace sp::world_parts {

void WorldBuilder::make_segments() {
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

bool WorldBuilder::index_free_of_route(const Vec3& q, double c) const {
  for (const auto& p : route_.path.samples()) {
    if (std::abs(p.s - c) < 40.0) continue;
    const Vec3 d = q - p.ground;
    if (std::abs(d.dot(p.tangent)) < 0.6 && d.dot(p.left) > segments_[0].xs.outer_lo - 2 &&
        d.dot(p.left) < segments_[0].xs.outer_hi + 2)
      return false;
  }
  return true;
}

void WorldBuilder::build_road_surface(int g) {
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

void WorldBuilder::add_sweep_along(int g, double s_a, double s_b, double lateral, const std::vector<Eigen::Vector2f>& profile,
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

void WorldBuilder::build_linear_features() {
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

void WorldBuilder::add_road_box(Material m, const PathSample& p, double lateral, double z_mid, const Vec3f& half, float albedo) {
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

void WorldBuilder::add_gantry(const PathSample& p, const CrossSection& xs) {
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

void WorldBuilder::add_overpass(const PathSample& p, const CrossSection& xs) {
  const double width = rng_.uniform(8, 16), clearance = rng_.uniform(5.0, 6.5), z0 = p.ground.z();
  const double lo = xs.outer_lo - 4.0, hi = xs.outer_hi + 4.0;
  const float alb = float(rng_.uniform(0.3, 0.55));
  add_road_box(Material::concrete, p, 0.5 * (lo + hi), z0 + clearance + 0.7, Vec3f(float(0.5 * width), float(0.5 * (hi - lo) + 20), 0.7f), alb);
  add_road_box(Material::concrete, p, 0.5 * (lo + hi), z0 + clearance + 1.8, Vec3f(float(0.5 * width), float(0.5 * (hi - lo) + 20), 0.15f), alb);
  for (double lat : {lo - 0.8, hi + 0.8})
    add_road_box(Material::concrete, p, lat, z0 + 0.5 * clearance - 0.5, Vec3f(float(0.5 * width), 0.8f, float(0.5 * clearance + 0.5)), alb);
}

}  // namespace sp::world_parts
