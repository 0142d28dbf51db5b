// Triangulated world geometry: the one surface both ray-casting backends intersect, so that
// they agree exactly. Cylinders are tessellated once, here.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "world/geometry.hpp"
#include "world/scene.hpp"

namespace ugvmav::world {

/// Sides of the prism that stands for a cylinder object (static world).
inline constexpr int kCylinderSides = 24;
/// Sides of the prism that stands for a robot body.
inline constexpr int kRobotBodySides = 16;

/// Triangles in the world frame (m). `source[t]` says what triangle t belongs to: a solid
/// index of sceneSolids(), or kFloorSource.
struct TriangleMesh {
  static constexpr int kFloorSource = -1;
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<int> source;

  /// A yawed box, footprint centre (m), yaw (rad), half extents (m), vertical extent (m).
  void appendBox(const Eigen::Vector2d& center, double yaw, const Eigen::Vector2d& half_size,
                 double z_min, double z_max, int source_index);
  /// A vertical prism of `sides` sides whose corners lie on the circle of `radius` m.
  void appendPrism(const Eigen::Vector2d& center, double radius, int sides, double z_min,
                   double z_max, int source_index);
  /// The horizontal rectangle [lower, upper] at height z, facing up.
  void appendQuad(const Eigen::Vector2d& lower, const Eigen::Vector2d& upper, double z,
                  int source_index);
};

/// The static world: the floor (z = 0 over the bounds plus one metre and the wall thickness) and
/// every solid of sceneSolids(scene), in that order.
TriangleMesh staticWorldMesh(const Scene& scene, const std::vector<Solid>& solids);

}  // namespace ugvmav::world
