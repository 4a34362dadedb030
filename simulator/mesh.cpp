#include "simulator/mesh.hpp"

#include <cmath>
#include <map>

#include "simulator/random.hpp"

namespace sp {

const MaterialProperties& material_properties(Material m) {
  static const MaterialProperties table[kMaterialCount] = {
      {0.0, false},   // asphalt
      {0.0, false},   // marking
      {0.0, false},   // sidewalk
      {0.0, false},   // curb
      {0.0, false},   // grass
      {0.0, false},   // gravel
      {0.0, false},   // wall
      {0.55, false},  // glass: most beams pass into the interior or return nothing
      {0.0, false},   // concrete
      {0.0, false},   // metal
      {0.0, true},    // sign
      {0.45, false},  // foliage: crowns are porous, returns come from inside them
      {0.0, false},   // bark
      {0.0, false},   // vehicle_body
      {0.5, false},   // vehicle_glass
      {0.0, false},   // rubber
      {0.6, false},   // fence: mesh and railings
  };
  return table[int(m)];
}

const char* material_name(Material m) {
  static const char* names[kMaterialCount] = {"asphalt", "marking", "sidewalk", "curb", "grass", "gravel",
                                              "wall", "glass", "concrete", "metal", "sign", "foliage",
                                              "bark", "vehicle_body", "vehicle_glass", "rubber", "fence"};
  return names[int(m)];
}

std::size_t MeshSet::triangle_count() const {
  std::size_t n = 0;
  for (const auto& m : meshes_) n += m.size();
  return n;
}

void MeshSet::add_triangle(Material m, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                           const Eigen::Vector3f& c, float albedo) {
  Mesh& mesh = (*this)[m];
  const auto base = std::uint32_t(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), {a, b, c});
  mesh.triangles.push_back({base, base + 1, base + 2});
  mesh.albedo.push_back(albedo);
}

void MeshSet::add_quad(Material m, const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                       const Eigen::Vector3f& d, float albedo) {
  Mesh& mesh = (*this)[m];
  const auto base = std::uint32_t(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), {a, b, c, d});
  mesh.triangles.push_back({base, base + 1, base + 2});
  mesh.triangles.push_back({base, base + 2, base + 3});
  mesh.albedo.insert(mesh.albedo.end(), {albedo, albedo});
}

void MeshSet::add_box(Material m, const Eigen::Vector3f& c, const Eigen::Matrix3f& R, const Eigen::Vector3f& h,
                      float albedo) {
  Eigen::Vector3f v[8];
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3f s((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
    v[i] = c + R * s;
  }
  static const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                  {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) add_quad(m, v[f[0]], v[f[1]], v[f[2]], v[f[3]], albedo);
}

void MeshSet::add_cylinder(Material m, const Eigen::Vector3f& base, const Eigen::Vector3f& axis, float radius,
                           float height, int segments, float albedo) {
  const Eigen::Vector3f a = axis.normalized();
  const Eigen::Vector3f u = a.unitOrthogonal(), w = a.cross(u);
  const Eigen::Vector3f top = base + a * height;
  for (int i = 0; i < segments; ++i) {
    const float t0 = 2.f * float(M_PI) * float(i) / float(segments);
    const float t1 = 2.f * float(M_PI) * float(i + 1) / float(segments);
    const Eigen::Vector3f r0 = radius * (std::cos(t0) * u + std::sin(t0) * w);
    const Eigen::Vector3f r1 = radius * (std::cos(t1) * u + std::sin(t1) * w);
    add_quad(m, base + r0, base + r1, top + r1, top + r0, albedo);
    add_triangle(m, top, top + r0, top + r1, albedo);
    add_triangle(m, base, base + r1, base + r0, albedo);
  }
}

void MeshSet::add_blob(Material m, const Eigen::Vector3f& centre, const Eigen::Vector3f& radii, float irregularity,
                       Rng& rng, float albedo) {
  // Icosahedron subdivided once (80 faces); each vertex displaced radially by a random factor.
  const float t = (1.f + std::sqrt(5.f)) / 2.f;
  std::vector<Eigen::Vector3f> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                    {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<std::uint32_t, 3>> f = {
      {0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6},
      {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10},
      {8, 6, 7}, {9, 8, 1}};
  for (auto& p : v) p.normalize();
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
  auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
    const auto key = std::minmax(a, b);
    auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    v.push_back((v[a] + v[b]).normalized());
    return mid[key] = std::uint32_t(v.size() - 1);
  };
  std::vector<std::array<std::uint32_t, 3>> f2;
  for (const auto& tri : f) {
    const auto a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
    f2.insert(f2.end(), {{tri[0], a, c}, {tri[1], b, a}, {tri[2], c, b}, {a, b, c}});
  }
  Mesh& mesh = (*this)[m];
  const auto base = std::uint32_t(mesh.vertices.size());
  for (const auto& p : v) {
    const float s = 1.f + irregularity * float(rng.uniform(-1.0, 1.0));
    mesh.vertices.push_back(centre + (p.cwiseProduct(radii) * s));
  }
  for (const auto& tri : f2) {
    mesh.triangles.push_back({base + tri[0], base + tri[1], base + tri[2]});
    mesh.albedo.push_back(albedo);
  }
}

void MeshSet::add_sweep(Material m, const std::vector<Eigen::Vector3f>& path,
                        const std::vector<Eigen::Vector3f>& lateral, const std::vector<Eigen::Vector2f>& profile,
                        float albedo) {
  // profile points (lateral offset, height) form a polyline; consecutive path samples are joined by quads.
  const Eigen::Vector3f up(0, 0, 1);
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
    for (std::size_t k = 0; k + 1 < profile.size(); ++k) {
      auto at = [&](std::size_t s, std::size_t p) {
        return Eigen::Vector3f(path[s] + lateral[s] * profile[p].x() + up * profile[p].y());
      };
      add_quad(m, at(i, k), at(i + 1, k), at(i + 1, k + 1), at(i, k + 1), albedo);
    }
}

}  // namespace sp
