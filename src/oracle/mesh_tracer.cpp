#include "oracle/mesh_tracer.h"

#include <cmath>
#include <cstring>
#include <limits>

#include <embree3/rtcore.h>
#include <glm/geometric.hpp>

namespace peakcast::oracle {

// Embree reports errors through a callback on the device; the first one is kept.
struct EmbreeErrorCallback {
  static void report(void* user, RTCError code, const char* str) {
    auto* t = static_cast<MeshTracer*>(user);
    std::lock_guard<std::mutex> lock(t->errorMutex_);
    if (t->error_.empty()) t->error_ = "Embree error " + std::to_string(int(code)) + ": " + (str ? str : "");
  }
};

Expected<std::shared_ptr<const MeshTracer>> MeshTracer::build(const IsoMesh& mesh) {
  std::shared_ptr<MeshTracer> tracer(new MeshTracer(mesh));
  RTCDevice device = rtcNewDevice(nullptr);
  if (!device) return Status::failure("Embree: cannot create a device (error " + std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
  tracer->device_ = device;
  rtcSetDeviceErrorFunction(device, &EmbreeErrorCallback::report, tracer.get());

  RTCScene scene = rtcNewScene(device);
  tracer->scene_ = scene;
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  const std::size_t nv = mesh.points.size(), nt = mesh.triangleCount();
  auto* vb = static_cast<float*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
  auto* ib = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt));
  if (vb && ib) {
    // The points came from VTK as float: narrowing them back is exact.
    for (std::size_t i = 0; i < nv; ++i)
      for (int k = 0; k < 3; ++k) vb[3 * i + k] = float(mesh.points[i][k]);
    std::memcpy(ib, mesh.triangles.data(), nt * 3 * sizeof(unsigned));
  }
  rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene);
  std::lock_guard<std::mutex> lock(tracer->errorMutex_);
  if (!tracer->error_.empty() || !vb || !ib)
    return Status::failure(tracer->error_.empty() ? std::string("Embree: cannot allocate the mesh buffers") : tracer->error_);
  return std::shared_ptr<const MeshTracer>(std::move(tracer));
}

MeshTracer::~MeshTracer() {
  if (scene_) rtcReleaseScene(static_cast<RTCScene>(scene_));
  if (device_) rtcReleaseDevice(static_cast<RTCDevice>(device_));
}

MeshHit MeshTracer::trace(const glm::dvec3& origin, const glm::dvec3& direction) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = float(origin.x);
  rh.ray.org_y = float(origin.y);
  rh.ray.org_z = float(origin.z);
  rh.ray.dir_x = float(direction.x);
  rh.ray.dir_y = float(direction.y);
  rh.ray.dir_z = float(direction.z);
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xffffffffu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(static_cast<RTCScene>(scene_), &context, &rh);
  MeshHit h;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
  h.hit = true;
  h.triangle = rh.hit.primID;
  h.t = double(rh.ray.tfar);
  h.b1 = double(rh.hit.u);
  h.b2 = double(rh.hit.v);
  // Möller–Trumbore in double on the triangle Embree chose: t and the barycentrics of the
  // plane hit, without the float rounding of the ray origin (which grows with |origin|).
  const std::uint32_t* tri = &mesh_.triangles[3 * std::size_t(h.triangle)];
  const glm::dvec3 p0 = mesh_.points[tri[0]], p1 = mesh_.points[tri[1]], p2 = mesh_.points[tri[2]];
  const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0;
  const glm::dvec3 pv = glm::cross(direction, e2);
  const double det = glm::dot(e1, pv);
  // Keep Embree's float answer only for a triangle seen exactly edge-on (det ≈ 0).
  if (std::abs(det) > 1e-12 * glm::length(e1) * glm::length(e2)) {
    const double inv = 1.0 / det;
    const glm::dvec3 tv = origin - p0;
    const glm::dvec3 qv = glm::cross(tv, e1);
    const double t = glm::dot(e2, qv) * inv;
    if (t >= 0.0 && std::isfinite(t)) {
      h.t = t;
      h.b1 = glm::dot(tv, pv) * inv;
      h.b2 = glm::dot(direction, qv) * inv;
    }
  }
  return h;
}

}  // namespace peakcast::oracle
