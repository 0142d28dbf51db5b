#include "world/ray_caster.hpp"

#include <stdexcept>

#include "world/geometry.hpp"
#include "world/ray_caster_backends.hpp"

namespace ugvmav::world {

void RayCaster::cast(const std::vector<Ray>& rays, std::vector<RayHit>& hits,
                     int ignore_robot) const {
  hits.resize(rays.size());
  cast(rays.data(), rays.size(), hits.data(), ignore_robot);
}

bool embreeAvailable() {
#ifdef UGVMAV_HAVE_EMBREE
  return true;
#else
  return false;
#endif
}

RayCasterBackend defaultRayCasterBackend() {
  return embreeAvailable() ? RayCasterBackend::Embree : RayCasterBackend::Bullet;
}

std::string toString(RayCasterBackend backend) {
  return backend == RayCasterBackend::Embree ? "embree" : "bullet";
}

RayCasterBackend parseRayCasterBackend(const std::string& name) {
  if (name == "bullet") return RayCasterBackend::Bullet;
  if (name == "embree") {
    if (!embreeAvailable()) {
      throw std::invalid_argument(
          "embree: this build has no Embree backend (libembree-dev missing)");
    }
    return RayCasterBackend::Embree;
  }
  throw std::invalid_argument("must be bullet or embree (" + name + ")");
}

std::unique_ptr<RayCaster> makeRayCaster(RayCasterBackend backend, const Scene& scene) {
  const TriangleMesh mesh = staticWorldMesh(scene, sceneSolids(scene));
#ifdef UGVMAV_HAVE_EMBREE
  if (backend == RayCasterBackend::Embree) return detail::makeEmbreeRayCaster(mesh);
#endif
  if (backend == RayCasterBackend::Embree) {
    throw std::invalid_argument("this build has no Embree backend");
  }
  return detail::makeBulletRayCaster(mesh);
}

namespace detail {

TriangleMesh robotBodyMesh(const RobotBody& body) {
  TriangleMesh mesh;
  mesh.appendPrism(Eigen::Vector2d::Zero(), body.radius, kRobotBodySides, 0.0,
                   body.z_max - body.z_min, 0);
  // appendPrism leaves out the bottom at local z = 0; a body above the floor (a flying MAV)
  // shows its underside, a body on the floor does not (it would tie with the floor).
  if (body.z_min > 1e-9) {
    const auto n = static_cast<std::uint32_t>(kRobotBodySides);
    for (std::uint32_t k = 1; k + 1 < n; ++k) {
      mesh.triangles.push_back({0, k + 1, k});
      mesh.source.push_back(0);
    }
  }
  return mesh;
}

Eigen::Vector3f facingNormal(const Eigen::Vector3f& normal, const Eigen::Vector3f& direction) {
  const Eigen::Vector3f unit = normal.normalized();
  return unit.dot(direction) > 0.0f ? Eigen::Vector3f(-unit) : unit;
}

}  // namespace detail
}  // namespace ugvmav::world
