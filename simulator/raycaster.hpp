#pragma once
// Ray casting against the world with Embree 3 (the only file that includes Embree's headers).
// A static scene (built once) plus instanced vehicle prototypes whose poses change every frame.
#include <Eigen/Core>
#include <memory>

#include "common/pose.hpp"
#include "simulator/mesh.hpp"

namespace sp {

struct RayHit {
  bool hit = false;
  float t = 0;                 // distance along the unit direction
  Eigen::Vector3f normal;      // world frame, unit
  Material material = Material::asphalt;
  float albedo = 0;
};

class RayCaster {
 public:
  explicit RayCaster(int threads = 0);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  void set_static(const MeshSet& meshes);
  int add_prototype(const MeshSet& meshes);             // returns the prototype id
  int add_instance(int prototype, float albedo_scale);  // returns the instance id
  void set_instance_pose(int instance, const Pose& T_w_object);
  void set_instance_enabled(int instance, bool enabled);
  void commit();  // after set_static / instance changes, before casting

  // Thread-safe after commit(). `dir` must be unit length.
  RayHit cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float t_near, float t_far) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sp
