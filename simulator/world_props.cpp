// Frontage and street furniture: buildings, walls, fences, hedges, bushes, clutter, poles, signs, trees,
// cross fences and parked cars.
#include "simulator/world_builder.hpp"

namespace sp::world_parts {

bool WorldBuilder::footprint_free(const Vec3& centre, const Vec3& ax, const Vec3& ay, double hx, double hy,
                    double margin) const {
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j) {
      const Vec3 q = centre + ax * (hx * i / 2.0) + ay * (hy * j / 2.0);
      if (index_->on_road(q, true, margin)) return false;
    }
  return true;
}

void WorldBuilder::build_frontage(int g, int side) {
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

Eigen::Matrix3f WorldBuilder::upright_frame(const PathSample& p, int side) const {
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

void WorldBuilder::add_building(const PathSample& p, int side, double front, double width) {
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

void WorldBuilder::add_wall(const PathSample& p, int side, double lateral, Material m) {
  const double len = rng_.uniform(5, 30), h = rng_.uniform(0.8, 2.6);
  const Eigen::Matrix3f R = upright_frame(p, side);
  const Vec3 c = p.ground + p.left * (side * lateral) + R.col(0).cast<double>() * (0.5 * len);
  if (!footprint_free(c, R.col(0).cast<double>(), R.col(1).cast<double>(), 0.5 * len, 0.15, -0.1)) return;
  const double z = ground_z(c);
  world_.static_meshes.add_box(m, f3(Vec3(c.x(), c.y(), z + 0.5 * h - 0.2)), R, Vec3f(float(0.5 * len), 0.15f, float(0.5 * h + 0.2)),
                               float(rng_.uniform(0.25, 0.55)));
}

void WorldBuilder::add_fence(const PathSample& p, int side, double lateral) {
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

void WorldBuilder::add_hedge(const PathSample& p, int side, double lateral) {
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

void WorldBuilder::add_bush(const PathSample& p, int side, double lateral) {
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

void WorldBuilder::add_clutter(const PathSample& p, int side, double lateral) {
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

void WorldBuilder::add_pole(const PathSample& p, int side, double lateral) {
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

void WorldBuilder::add_sign(const PathSample& p, int side, double lateral) {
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

void WorldBuilder::add_tree(const PathSample& p, int side, double lateral) {
  const Vec3 q = p.ground + p.left * (side * lateral);
  add_tree_at(q);
}

void WorldBuilder::add_tree_at(const Vec3& q) {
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

void WorldBuilder::add_cross_fence(const PathSample& p, int side, double start) {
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

void WorldBuilder::build_parked_cars() {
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

}  // namespace sp::world_parts
