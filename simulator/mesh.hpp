#pragma once
// Triangle meshes of the simulated world, one mesh per material, each triangle with its own albedo so that
// every object has its own shade.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

namespace sp {

enum class Material : std::uint8_t {
  asphalt, marking, sidewalk, curb, grass, gravel, wall, glass, concrete, metal, sign, foliage, bark,
  vehicle_body, vehicle_glass, rubber, fence, count
};
constexpr int kMaterialCount = int(Material::count);

struct MaterialProperties {
  double pass_through;  // probability that a ray continues through the surface (foliage, glass, mesh fences)
  bool retroreflective; // traffic signs, plates: bright at any incidence
};
const MaterialProperties& material_properties(Material m);
const char* material_name(Material m);

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<float> albedo;  // one per triangle

  std::size_t size() const { return triangles.size(); }
};

class Rng;

// A mesh per material plus primitive builders. All shapes take world-space placement.
class MeshSet {
 public:
  MeshSet() : meshes_(kMaterialCount) {}
  Mesh& operator[](Material m) { return meshes_[std::size_t(m)]; }
  const Mesh& operator[](Material m) const { return meshes_[std::size_t(m)]; }
  std::size_t triangle_count() const;

  void add_triangle(Material m, const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                    float albedo);
  void add_quad(Material m, const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                const Eigen::Vector3f& d, float albedo);
  // Oriented box: centre, rotation (columns = box axes), half extents.
  void add_box(Material m, const Eigen::Vector3f& centre, const Eigen::Matrix3f& R, const Eigen::Vector3f& half,
               float albedo);
  // Vertical-ish cylinder from `base` along `axis` (unit), `segments` sides, capped.
  void add_cylinder(Material m, const Eigen::Vector3f& base, const Eigen::Vector3f& axis, float radius,
                    float height, int segments, float albedo);
  // Irregular blob (tree crown, bush): an icosphere with noisy radius and per-axis scale.
  void add_blob(Material m, const Eigen::Vector3f& centre, const Eigen::Vector3f& radii, float irregularity,
                Rng& rng, float albedo);
  // Extruded 2-D profile (in the plane spanned by `lateral` and world up) along a polyline.
  void add_sweep(Material m, const std::vector<Eigen::Vector3f>& path, const std::vector<Eigen::Vector3f>& lateral,
                 const std::vector<Eigen::Vector2f>& profile, float albedo);

 private:
  std::vector<Mesh> meshes_;
};

}  // namespace sp
