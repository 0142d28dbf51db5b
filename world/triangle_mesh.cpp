#include "world/triangle_mesh.hpp"
#include "world/numeric.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace ugvmav::world {
namespace {

constexpr double kOnFloor = 1e-9;  // m: a solid whose bottom is this low stands on the floor

}  // namespace

void TriangleMesh::appendBox(const Eigen::Vector2d& center, double yaw,
                             const Eigen::Vector2d& half_size, double z_min, double z_max,
                             int source_index) {
  const auto first = static_cast<std::uint32_t>(vertices.size());
  const Eigen::Rotation2Dd rotation(yaw);
  // Corners counter-clockwise seen from above: bottom 0-3, top 4-7.
  const Eigen::Vector2d corners[4] = {{-half_size.x(), -half_size.y()},
                                      {half_size.x(), -half_size.y()},
                                      {half_size.x(), half_size.y()},
                                      {-half_size.x(), half_size.y()}};
  for (const double z : {z_min, z_max}) {
    for (const Eigen::Vector2d& corner : corners) {
      const Eigen::Vector2d point = center + rotation * corner;
      vertices.emplace_back(static_cast<float>(point.x()), static_cast<float>(point.y()),
                            static_cast<float>(z));
    }
  }
  auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    triangles.push_back({first + a, first + b, first + c});
    source.push_back(source_index);
  };
  // Outward-facing (counter-clockwise seen from outside).
  // A bottom face on the floor is never seen and would tie with the floor: left out.
  if (z_min > kOnFloor) add(0, 2, 1), add(0, 3, 2);
  add(4, 5, 6), add(4, 6, 7);  // top
  for (std::uint32_t i = 0; i < 4; ++i) {
    const std::uint32_t j = (i + 1) % 4;
    add(i, j, j + 4), add(i, j + 4, i + 4);
  }
}

void TriangleMesh::appendPrism(const Eigen::Vector2d& center, double radius, int sides,
                               double z_min, double z_max, int source_index) {
  const auto first = static_cast<std::uint32_t>(vertices.size());
  const auto n = static_cast<std::uint32_t>(sides);
  for (const double z : {z_min, z_max}) {
    for (int k = 0; k < sides; ++k) {
      const double angle = 2.0 * kPi * k / sides;
      vertices.emplace_back(static_cast<float>(center.x() + radius * std::cos(angle)),
                            static_cast<float>(center.y() + radius * std::sin(angle)),
                            static_cast<float>(z));
    }
  }
  auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    triangles.push_back({first + a, first + b, first + c});
    source.push_back(source_index);
  };
  for (std::uint32_t k = 1; k + 1 < n; ++k) {
    if (z_min > kOnFloor) add(0, k + 1, k);  // bottom fan, facing down (none on the floor)
    add(n, n + k, n + k + 1);                // top fan, facing up
  }
  for (std::uint32_t k = 0; k < n; ++k) {
    const std::uint32_t next = (k + 1) % n;
    add(k, next, next + n), add(k, next + n, k + n);
  }
}

void TriangleMesh::appendQuad(const Eigen::Vector2d& lower, const Eigen::Vector2d& upper, double z,
                              int source_index) {
  const auto first = static_cast<std::uint32_t>(vertices.size());
  const auto zf = static_cast<float>(z);
  vertices.emplace_back(static_cast<float>(lower.x()), static_cast<float>(lower.y()), zf);
  vertices.emplace_back(static_cast<float>(upper.x()), static_cast<float>(lower.y()), zf);
  vertices.emplace_back(static_cast<float>(upper.x()), static_cast<float>(upper.y()), zf);
  vertices.emplace_back(static_cast<float>(lower.x()), static_cast<float>(upper.y()), zf);
  triangles.push_back({first, first + 1, first + 2});
  triangles.push_back({first, first + 2, first + 3});
  source.push_back(source_index);
  source.push_back(source_index);
}

TriangleMesh staticWorldMesh(const Scene& scene, const std::vector<Solid>& solids) {
  TriangleMesh mesh;
  const Eigen::Vector2d margin = Eigen::Vector2d::Constant(scene.wall_thickness + 1.0);
  mesh.appendQuad(scene.bounds_min - margin, scene.bounds_max + margin, 0.0,
                  TriangleMesh::kFloorSource);
  for (std::size_t i = 0; i < solids.size(); ++i) {
    const Solid& solid = solids[i];
    if (solid.shape == SolidShape::Cylinder) {
      mesh.appendPrism(solid.center, solid.radius, kCylinderSides, solid.z_min, solid.z_max,
                       static_cast<int>(i));
    } else {
      mesh.appendBox(solid.center, solid.yaw, solid.half_size, solid.z_min, solid.z_max,
                     static_cast<int>(i));
    }
  }
  return mesh;
}

}  // namespace ugvmav::world
