// Fast ray casting with Embree 3 over the shared triangle mesh. Embree types stay in this file.
#include <embree3/rtcore.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "world/ray_caster_backends.hpp"

namespace ugvmav::world::detail {
namespace {

// An intersect context that also names the robot geometry to skip.
struct SkipContext {
  RTCIntersectContext context;  // first member: Embree passes a pointer to it to the filter
  unsigned skip_geometry;
};

// Intersect filter on robot geometries: rejects hits on the geometry the context skips.
void skipOwnBody(const RTCFilterFunctionNArguments* arguments) {
  const auto* context = reinterpret_cast<const SkipContext*>(arguments->context);
  for (unsigned i = 0; i < arguments->N; ++i) {
    if (arguments->valid[i] != -1) continue;
    if (RTCHitN_geomID(arguments->hit, arguments->N, i) == context->skip_geometry) {
      arguments->valid[i] = 0;
    }
  }
}

void throwOnError(void*, RTCError code, const char* message) {
  throw std::runtime_error("Embree error " + std::to_string(static_cast<int>(code)) + ": " +
                           (message ? message : ""));
}

// Fills a new triangle geometry's buffers from a mesh (vertices moved by `place`).
template <typename Place>
void fillGeometry(RTCGeometry geometry, const TriangleMesh& mesh, Place place) {
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                               RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                               mesh.vertices.size()));
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Eigen::Vector3f point = place(mesh.vertices[v]);
    vertices[3 * v] = point.x(), vertices[3 * v + 1] = point.y(), vertices[3 * v + 2] = point.z();
  }
  auto* indices = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                              3 * sizeof(unsigned), mesh.triangles.size()));
  std::memcpy(indices, mesh.triangles.data(), mesh.triangles.size() * 3 * sizeof(unsigned));
}

class EmbreeRayCaster final : public RayCaster {
 public:
  explicit EmbreeRayCaster(const TriangleMesh& mesh) : static_source_(mesh.source) {
    // One build thread: the scenes are small (the top level holds one instance per robot and is
    // rebuilt whenever a sensor casts), and TBB's hand-offs between threads cost more than the
    // build (two threads made whole runs slower than one). Casts run on the callers' threads.
    device_ = rtcNewDevice("threads=1");
    if (device_ == nullptr) {
      throw std::runtime_error("Embree: cannot create a device (error " +
                               std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
    }
    rtcSetDeviceErrorFunction(device_, throwOnError, nullptr);
    // Two levels: the static world is built once into its own high-quality BVH and instanced
    // into the top scene, which holds the robot bodies; moving robots rebuilds only the top.
    static_scene_ = rtcNewScene(device_);
    rtcSetSceneBuildQuality(static_scene_, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(geometry, RTC_BUILD_QUALITY_HIGH);
    fillGeometry(geometry, mesh, [](const Eigen::Vector3f& v) { return v; });
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(static_scene_, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(static_scene_);

    scene_ = rtcNewScene(device_);
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_DYNAMIC);
    RTCGeometry instance = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(instance, static_scene_);
    const float identity[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, identity);
    rtcCommitGeometry(instance);
    static_instance_ = rtcAttachGeometry(scene_, instance);
    rtcReleaseGeometry(instance);
    rtcCommitScene(scene_);
  }

  ~EmbreeRayCaster() override {
    rtcReleaseScene(scene_);
    rtcReleaseScene(static_scene_);
    rtcReleaseDevice(device_);
  }

  RayCasterBackend backend() const override { return RayCasterBackend::Embree; }

  void setRobotBodies(const std::vector<RobotBody>& bodies) override {
    for (const unsigned id : robot_geometries_) rtcDetachGeometry(scene_, id);
    robot_geometries_.clear();
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      const RobotBody& body = bodies[i];
      const float c = static_cast<float>(std::cos(body.yaw)),
                  s = static_cast<float>(std::sin(body.yaw));
      const float x = static_cast<float>(body.position.x()),
                  y = static_cast<float>(body.position.y());
      const float z = static_cast<float>(body.z_min);
      RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
      fillGeometry(geometry, robotBodyMesh(body), [&](const Eigen::Vector3f& v) {
        return Eigen::Vector3f(x + c * v.x() - s * v.y(), y + s * v.x() + c * v.y(), z + v.z());
      });
      rtcSetGeometryIntersectFilterFunction(geometry, skipOwnBody);
      rtcCommitGeometry(geometry);
      robot_geometries_.push_back(rtcAttachGeometry(scene_, geometry));
      rtcReleaseGeometry(geometry);
    }
    rtcCommitScene(scene_);
  }

  void cast(const Ray* rays, std::size_t count, RayHit* hits, int ignore_robot) const override {
    SkipContext context;
    rtcInitIntersectContext(&context.context);
    context.context.flags =
        RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // sensor beams fan out from one origin
    context.skip_geometry =
        ignore_robot >= 0 && ignore_robot < static_cast<int>(robot_geometries_.size())
            ? robot_geometries_[static_cast<std::size_t>(ignore_robot)]
            : RTC_INVALID_GEOMETRY_ID;
    // Packets of 16 rays (coherent sensor beams share an origin), the last one padded.
    constexpr std::size_t kPacket = 16;
    for (std::size_t first = 0; first < count; first += kPacket) {
      const std::size_t lanes = std::min(kPacket, count - first);
      alignas(64) int valid[kPacket];
      alignas(64) RTCRayHit16 packet;
      for (std::size_t lane = 0; lane < kPacket; ++lane) {
        valid[lane] = lane < lanes ? -1 : 0;
        const Ray& ray = rays[first + std::min(lane, lanes - 1)];
        packet.ray.org_x[lane] = ray.origin.x();
        packet.ray.org_y[lane] = ray.origin.y();
        packet.ray.org_z[lane] = ray.origin.z();
        packet.ray.dir_x[lane] = ray.direction.x();
        packet.ray.dir_y[lane] = ray.direction.y();
        packet.ray.dir_z[lane] = ray.direction.z();
        packet.ray.tnear[lane] = ray.range_min;
        packet.ray.tfar[lane] = ray.range_max;
        packet.ray.time[lane] = 0.0f;
        packet.ray.mask[lane] = 0xFFFFFFFFu;
        packet.ray.id[lane] = static_cast<unsigned>(lane);
        packet.ray.flags[lane] = 0;
        packet.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
        packet.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene_, &context.context, &packet);
      for (std::size_t lane = 0; lane < lanes; ++lane) {
        const Ray& ray = rays[first + lane];
        RayHit& hit = hits[first + lane];
        hit = RayHit{};
        const unsigned geometry = packet.hit.geomID[lane];
        if (geometry == RTC_INVALID_GEOMETRY_ID) continue;
        hit.range = packet.ray.tfar[lane];
        hit.point = ray.origin + hit.range * ray.direction;
        hit.normal = facingNormal(
            Eigen::Vector3f(packet.hit.Ng_x[lane], packet.hit.Ng_y[lane], packet.hit.Ng_z[lane]),
            ray.direction);
        if (packet.hit.instID[0][lane] == static_instance_) {
          hit.kind = HitKind::Static;
          hit.index = static_source_[packet.hit.primID[lane]];
        } else {
          hit.kind = HitKind::Robot;
          for (std::size_t r = 0; r < robot_geometries_.size(); ++r) {
            if (robot_geometries_[r] == geometry) hit.index = static_cast<int>(r);
          }
        }
      }
    }
  }

 private:
  RTCDevice device_ = nullptr;
  RTCScene static_scene_ = nullptr;  // the static world, built once
  RTCScene scene_ = nullptr;         // its instance and the robot bodies
  unsigned static_instance_ = RTC_INVALID_GEOMETRY_ID;
  std::vector<unsigned> robot_geometries_;
  std::vector<int> static_source_;
};

}  // namespace

std::unique_ptr<RayCaster> makeEmbreeRayCaster(const TriangleMesh& static_mesh) {
  return std::make_unique<EmbreeRayCaster>(static_mesh);
}

}  // namespace ugvmav::world::detail
