// Ray casting against the world: one interface, two backends (Bullet as the reference, Embree 3
// for speed) over the same triangles (world/triangle_mesh.hpp), plus robot bodies that move.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "world/scene.hpp"

namespace ugvmav::world {

/// A ray in the world frame: origin (m), unit direction, cast over [range_min, range_max] (m).
struct Ray {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  Eigen::Vector3f direction = Eigen::Vector3f::UnitX();
  float range_min = 0.0f;
  float range_max = 1.0f;
};

/// What a ray hit first.
enum class HitKind : std::uint8_t { Miss, Static, Robot };

/// Result of one ray.
struct RayHit {
  HitKind kind = HitKind::Miss;
  float range = 0.0f;                                ///< m from the origin; 0 on a miss
  Eigen::Vector3f point = Eigen::Vector3f::Zero();   ///< world, m
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  ///< unit, facing the ray's origin
  /// Static: the solid's index in World::solids() / sceneSolids() (-1: the floor).
  /// Robot: the robot body's index as given to setRobotBodies().
  int index = -1;
};

/// A robot body for rays: a vertical cylinder (a prism of kRobotBodySides sides), world frame.
struct RobotBody {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< m
  double yaw = 0.0;                                    ///< rad (turns the prism)
  double z_min = 0.0;                                  ///< m
  double z_max = 0.0;                                  ///< m
  double radius = 0.0;                                 ///< m
};

/// Ray-casting backends.
enum class RayCasterBackend { Bullet, Embree };

/// Casts batches of rays. `cast` is const and may run on several threads at once; the hit of
/// ray i is always written to slot i, so results do not depend on thread timing.
class RayCaster {
 public:
  virtual ~RayCaster() = default;
  virtual RayCasterBackend backend() const = 0;
  /// Places the robot bodies (call after each physics step). Not thread-safe with cast().
  virtual void setRobotBodies(const std::vector<RobotBody>& bodies) = 0;
  /// Casts `count` rays into `hits`. Hits on robot body `ignore_robot` (the sensor's own
  /// body; -1 for none) are skipped.
  virtual void cast(const Ray* rays, std::size_t count, RayHit* hits,
                    int ignore_robot = -1) const = 0;
  /// The same for vectors; `hits` is resized to the number of rays.
  void cast(const std::vector<Ray>& rays, std::vector<RayHit>& hits, int ignore_robot = -1) const;
};

/// True when this build has the Embree backend.
bool embreeAvailable();
/// Embree where built, else Bullet.
RayCasterBackend defaultRayCasterBackend();
/// "bullet" / "embree".
std::string toString(RayCasterBackend backend);
/// Parses "bullet" or "embree"; throws std::invalid_argument otherwise or when the backend is
/// not in this build.
RayCasterBackend parseRayCasterBackend(const std::string& name);

/// A ray caster over the scene's static geometry (sceneSolids order) and no robots yet.
std::unique_ptr<RayCaster> makeRayCaster(RayCasterBackend backend, const Scene& scene);

}  // namespace ugvmav::world
