// Terrain: the height field under and beside the roads, and forests.
#include "simulator/world_builder.hpp"

namespace sp::world_parts {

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

WorldBuilder::Surface WorldBuilder::surface(const Vec3& q) const {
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

void WorldBuilder::build_terrain() {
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

void WorldBuilder::build_forest() {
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

}  // namespace sp::world_parts
