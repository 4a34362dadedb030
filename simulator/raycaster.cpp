#include "simulator/raycaster.hpp"

#include <embree3/rtcore.h>

#include <string>
#include <vector>

#include "common/error.hpp"

namespace sp {

namespace {
// Materials and per-triangle albedo of one Embree scene, indexed by geometry id.
struct SceneTables {
  std::vector<Material> material;
  std::vector<std::vector<float>> albedo;
};

// Embree calls this from C code: never throw through it; the error is picked up by check().
void error_callback(void* user, RTCError code, const char* message) {
  auto* last = static_cast<std::string*>(user);
  if (last->empty()) *last = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}
}  // namespace

struct RayCaster::Impl {
  std::string last_error;
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  RTCScene static_scene = nullptr;
  unsigned static_instance = RTC_INVALID_GEOMETRY_ID;
  SceneTables static_tables;
  std::vector<RTCScene> prototypes;
  std::vector<SceneTables> prototype_tables;
  struct Instance {
    unsigned geom_id;
    RTCGeometry geom;
    int prototype;
    float albedo_scale;
    Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
    bool enabled = true;
  };
  std::vector<Instance> instances;
  std::vector<int> instance_of_geom;  // top-scene geometry id -> instance index (-1: static)

  RTCScene build_scene(const MeshSet& meshes, SceneTables& tables, bool high_quality) {
    RTCScene scene = rtcNewScene(device);
    if (high_quality) rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    for (int m = 0; m < kMaterialCount; ++m) {
      const Mesh& mesh = meshes[Material(m)];
      if (mesh.triangles.empty()) continue;
      RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                            3 * sizeof(float), mesh.vertices.size()));
      for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
        for (int k = 0; k < 3; ++k) v[3 * i + std::size_t(k)] = mesh.vertices[i][k];
      auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(unsigned), mesh.triangles.size()));
      for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
        for (int k = 0; k < 3; ++k) idx[3 * i + std::size_t(k)] = mesh.triangles[i][std::size_t(k)];
      rtcCommitGeometry(g);
      const unsigned id = rtcAttachGeometry(scene, g);
      rtcReleaseGeometry(g);
      if (tables.material.size() <= id) {
        tables.material.resize(id + 1);
        tables.albedo.resize(id + 1);
      }
      tables.material[id] = Material(m);
      tables.albedo[id] = mesh.albedo;
    }
    rtcCommitScene(scene);
    return scene;
  }

  unsigned attach_instance(RTCScene scene, RTCGeometry* out) {
    RTCGeometry inst = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(inst, scene);
    rtcSetGeometryTimeStepCount(inst, 1);
    const float identity[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, identity);
    rtcCommitGeometry(inst);
    const unsigned id = rtcAttachGeometry(top, inst);
    if (out) *out = inst;
    else rtcReleaseGeometry(inst);
    return id;
  }
};

RayCaster::RayCaster(int threads) : impl_(std::make_unique<Impl>()) {
  const std::string cfg = threads > 0 ? "threads=" + std::to_string(threads) : "";
  impl_->device = rtcNewDevice(cfg.empty() ? nullptr : cfg.c_str());
  if (!impl_->device) throw Error("Embree: cannot create device");
  rtcSetDeviceErrorFunction(impl_->device, error_callback, &impl_->last_error);
  impl_->top = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->top, RTC_SCENE_FLAG_DYNAMIC);
}

RayCaster::~RayCaster() {
  for (auto& inst : impl_->instances) rtcReleaseGeometry(inst.geom);
  for (RTCScene s : impl_->prototypes) rtcReleaseScene(s);
  if (impl_->static_scene) rtcReleaseScene(impl_->static_scene);
  rtcReleaseScene(impl_->top);
  rtcReleaseDevice(impl_->device);
}

void RayCaster::set_static(const MeshSet& meshes) {
  if (impl_->static_scene) throw Error("RayCaster: static scene already set");
  impl_->static_scene = impl_->build_scene(meshes, impl_->static_tables, true);
  impl_->static_instance = impl_->attach_instance(impl_->static_scene, nullptr);
  if (impl_->instance_of_geom.size() <= impl_->static_instance) impl_->instance_of_geom.resize(impl_->static_instance + 1, -1);
  impl_->instance_of_geom[impl_->static_instance] = -1;
}

int RayCaster::add_prototype(const MeshSet& meshes) {
  impl_->prototype_tables.emplace_back();
  impl_->prototypes.push_back(impl_->build_scene(meshes, impl_->prototype_tables.back(), false));
  return int(impl_->prototypes.size() - 1);
}

int RayCaster::add_instance(int prototype, float albedo_scale) {
  if (prototype < 0 || std::size_t(prototype) >= impl_->prototypes.size()) throw Error("RayCaster: bad prototype id");
  Impl::Instance inst;
  inst.prototype = prototype;
  inst.albedo_scale = albedo_scale;
  inst.geom_id = impl_->attach_instance(impl_->prototypes[std::size_t(prototype)], &inst.geom);
  if (impl_->instance_of_geom.size() <= inst.geom_id) impl_->instance_of_geom.resize(inst.geom_id + 1, -1);
  impl_->instance_of_geom[inst.geom_id] = int(impl_->instances.size());
  impl_->instances.push_back(inst);
  return int(impl_->instances.size() - 1);
}

void RayCaster::set_instance_pose(int instance, const Pose& T) {
  auto& inst = impl_->instances.at(std::size_t(instance));
  float xfm[12];
  const Eigen::Matrix4d M = T.matrix();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 3; ++r) xfm[c * 3 + r] = float(M(r, c));
  rtcSetGeometryTransform(inst.geom, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
  rtcCommitGeometry(inst.geom);
  inst.R = T.linear().cast<float>();
}

void RayCaster::set_instance_enabled(int instance, bool enabled) {
  auto& inst = impl_->instances.at(std::size_t(instance));
  if (inst.enabled == enabled) return;
  inst.enabled = enabled;
  if (enabled) rtcEnableGeometry(inst.geom);
  else rtcDisableGeometry(inst.geom);
}

void RayCaster::commit() {
  rtcCommitScene(impl_->top);
  if (!impl_->last_error.empty()) throw Error(impl_->last_error);
}

RayHit RayCaster::cast(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_near, float t_far) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = o.x(), rh.ray.org_y = o.y(), rh.ray.org_z = o.z();
  rh.ray.dir_x = d.x(), rh.ray.dir_y = d.y(), rh.ray.dir_z = d.z();
  rh.ray.tnear = t_near;
  rh.ray.tfar = t_far;
  rh.ray.time = 0;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->top, &ctx, &rh);
  RayHit out;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return out;
  out.hit = true;
  out.t = rh.ray.tfar;
  Eigen::Vector3f n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  const int inst = impl_->instance_of_geom[rh.hit.instID[0]];
  const SceneTables* tables = &impl_->static_tables;
  float scale = 1.f;
  if (inst >= 0) {
    const auto& I = impl_->instances[std::size_t(inst)];
    n = I.R * n;  // Embree reports instance normals in object space
    tables = &impl_->prototype_tables[std::size_t(I.prototype)];
    scale = I.albedo_scale;
  }
  out.normal = n.normalized();
  out.material = tables->material[rh.hit.geomID];
  const Material m = out.material;
  // Vehicle paint takes the instance's colour; glass, tyres and plates keep theirs.
  const float base = tables->albedo[rh.hit.geomID][rh.hit.primID];
  out.albedo = m == Material::vehicle_body ? base * scale : base;
  return out;
}

}  // namespace sp
