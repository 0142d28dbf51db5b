#include "world/geometry.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace ugvmav::world {
namespace {

// The point in the box's own frame (origin at its centre, x along its yaw).
Eigen::Vector2d toBoxFrame(const Solid& solid, const Eigen::Vector2d& point) {
  return Eigen::Rotation2Dd(-solid.yaw) * (point - solid.center);
}

Solid makeBox(SolidSource source, int index, const Eigen::Vector2d& center, double yaw,
              const Eigen::Vector2d& half_size, double z_min, double z_max) {
  Solid solid;
  solid.shape = SolidShape::Box;
  solid.source = source;
  solid.source_index = index;
  solid.center = center;
  solid.yaw = yaw;
  solid.half_size = half_size;
  solid.z_min = z_min;
  solid.z_max = z_max;
  return solid;
}

// Non-free map cells merged greedily into axis-aligned rectangles of cells.
void appendMapCellBoxes(const MapImage& map, double wall_height, std::vector<Solid>& solids) {
  const int width = map.width, height = map.height;
  std::vector<char> used(static_cast<std::size_t>(width) * height, 0);
  auto solid = [&](int column, int row) {
    const std::size_t index = static_cast<std::size_t>(row) * width + column;
    return map.cells[index] != MapCell::Free && !used[index];
  };
  for (int row = 0; row < height; ++row) {
    for (int column = 0; column < width; ++column) {
      if (!solid(column, row)) continue;
      int run_end = column;
      while (run_end + 1 < width && solid(run_end + 1, row)) ++run_end;
      int top = row;
      auto row_is_solid = [&](int candidate) {
        for (int c = column; c <= run_end; ++c) {
          if (!solid(c, candidate)) return false;
        }
        return true;
      };
      while (top + 1 < height && row_is_solid(top + 1)) ++top;
      for (int r = row; r <= top; ++r) {
        for (int c = column; c <= run_end; ++c) used[static_cast<std::size_t>(r) * width + c] = 1;
      }
      const Eigen::Vector2d lower = map.origin + map.resolution * Eigen::Vector2d(column, row);
      const Eigen::Vector2d upper =
          map.origin + map.resolution * Eigen::Vector2d(run_end + 1, top + 1);
      solids.push_back(makeBox(SolidSource::MapCells, -1, 0.5 * (lower + upper), 0.0,
                               0.5 * (upper - lower), 0.0, wall_height));
      column = run_end;
    }
  }
}

}  // namespace

bool Solid::footprintContains(const Eigen::Vector2d& point) const {
  if (shape == SolidShape::Cylinder) return (point - center).squaredNorm() <= radius * radius;
  const Eigen::Vector2d local = toBoxFrame(*this, point);
  return std::abs(local.x()) <= half_size.x() && std::abs(local.y()) <= half_size.y();
}

bool Solid::footprintOverlapsDisc(const Eigen::Vector2d& disc_center, double disc_radius,
                                  double tolerance) const {
  if (shape == SolidShape::Cylinder) {
    return (disc_center - center).norm() < radius + disc_radius - tolerance;
  }
  const Eigen::Vector2d local = toBoxFrame(*this, disc_center);
  const Eigen::Vector2d nearest(std::clamp(local.x(), -half_size.x(), half_size.x()),
                                std::clamp(local.y(), -half_size.y(), half_size.y()));
  return (local - nearest).norm() < disc_radius - tolerance;
}

void Solid::footprintBounds(Eigen::Vector2d& lower, Eigen::Vector2d& upper) const {
  Eigen::Vector2d extent;
  if (shape == SolidShape::Cylinder) {
    extent = Eigen::Vector2d(radius, radius);
  } else {
    const double c = std::abs(std::cos(yaw)), s = std::abs(std::sin(yaw));
    extent = Eigen::Vector2d(c * half_size.x() + s * half_size.y(),
                             s * half_size.x() + c * half_size.y());
  }
  lower = center - extent;
  upper = center + extent;
}

std::vector<Solid> objectSolids(const SceneObject& object, int object_index) {
  std::vector<Solid> solids;
  const Eigen::Vector2d half = 0.5 * object.size;
  switch (object.type) {
    case ObjectType::Cylinder: {
      Solid solid;
      solid.shape = SolidShape::Cylinder;
      solid.source = SolidSource::Object;
      solid.source_index = object_index;
      solid.center = object.center;
      solid.radius = object.radius;
      solid.z_min = 0.0;
      solid.z_max = object.height;
      solids.push_back(solid);
      break;
    }
    case ObjectType::Desk:
      if (object.legs) {
        const double leg_top = object.height - kTableTopThickness;
        solids.push_back(makeBox(SolidSource::Object, object_index, object.center, object.yaw, half,
                                 leg_top, object.height));
        const Eigen::Vector2d leg_half(0.5 * object.leg_width, 0.5 * object.leg_width);
        const Eigen::Rotation2Dd rotation(object.yaw);
        for (const double sx : {-1.0, 1.0}) {
          for (const double sy : {-1.0, 1.0}) {
            const Eigen::Vector2d offset(sx * (half.x() - leg_half.x()),
                                         sy * (half.y() - leg_half.y()));
            solids.push_back(makeBox(SolidSource::Object, object_index,
                                     object.center + rotation * offset, object.yaw, leg_half, 0.0,
                                     leg_top));
          }
        }
        break;
      }
      [[fallthrough]];
    case ObjectType::Box:
      solids.push_back(makeBox(SolidSource::Object, object_index, object.center, object.yaw, half,
                               0.0, object.height));
      break;
  }
  return solids;
}

std::vector<Solid> sceneSolids(const Scene& scene) {
  std::vector<Solid> solids;
  const double t = scene.wall_thickness;
  const Eigen::Vector2d lo = scene.bounds_min, hi = scene.bounds_max;
  const Eigen::Vector2d middle = 0.5 * (lo + hi);
  const Eigen::Vector2d size = hi - lo;
  // Outer walls lie outside the floor rectangle, so they take no floor area; the south and
  // north walls span the corners.
  solids.push_back(makeBox(SolidSource::OuterWall, 0, {middle.x(), lo.y() - 0.5 * t}, 0.0,
                           {0.5 * size.x() + t, 0.5 * t}, 0.0, scene.wall_height));
  solids.push_back(makeBox(SolidSource::OuterWall, 1, {middle.x(), hi.y() + 0.5 * t}, 0.0,
                           {0.5 * size.x() + t, 0.5 * t}, 0.0, scene.wall_height));
  solids.push_back(makeBox(SolidSource::OuterWall, 2, {lo.x() - 0.5 * t, middle.y()}, 0.0,
                           {0.5 * t, 0.5 * size.y()}, 0.0, scene.wall_height));
  solids.push_back(makeBox(SolidSource::OuterWall, 3, {hi.x() + 0.5 * t, middle.y()}, 0.0,
                           {0.5 * t, 0.5 * size.y()}, 0.0, scene.wall_height));
  for (std::size_t index = 0; index < scene.walls.size(); ++index) {
    const WallSegment& wall = scene.walls[index];
    const Eigen::Vector2d direction = wall.end - wall.start;
    solids.push_back(makeBox(SolidSource::Wall, static_cast<int>(index),
                             0.5 * (wall.start + wall.end),
                             std::atan2(direction.y(), direction.x()),
                             {0.5 * direction.norm() + 0.5 * t, 0.5 * t}, 0.0, scene.wall_height));
  }
  if (scene.map_image) appendMapCellBoxes(*scene.map_image, scene.wall_height, solids);
  for (std::size_t index = 0; index < scene.objects.size(); ++index) {
    for (const Solid& solid : objectSolids(scene.objects[index], static_cast<int>(index))) {
      solids.push_back(solid);
    }
  }
  return solids;
}

double Solid::surfaceDistance(const Eigen::Vector3d& point) const {
  // q: per axis, how far the point lies outside the slab of that axis (negative inside).
  const double half_height = 0.5 * (z_max - z_min);
  const double qz = std::abs(point.z() - 0.5 * (z_min + z_max)) - half_height;
  Eigen::Vector3d q;
  if (shape == SolidShape::Box) {
    const Eigen::Vector2d local = toBoxFrame(*this, point.head<2>());
    q = Eigen::Vector3d(std::abs(local.x()) - half_size.x(), std::abs(local.y()) - half_size.y(),
                        qz);
  } else {
    q = Eigen::Vector3d((point.head<2>() - center).norm() - radius, -1e300, qz);
  }
  const Eigen::Vector3d outside = q.cwiseMax(0.0);
  if (outside.squaredNorm() > 0.0) return outside.norm();
  return -q.maxCoeff();
}

double distanceToSurfaces(const std::vector<Solid>& solids, const Eigen::Vector3d& point) {
  double best = std::abs(point.z());
  for (const Solid& solid : solids) best = std::min(best, solid.surfaceDistance(point));
  return best;
}

const Solid* solidAtStart(const std::vector<Solid>& solids, const Eigen::Vector2d& position,
                          RobotType type, double clearance) {
  const double radius = defaultFootprintRadius(type) + clearance;
  const double body_top = defaultBodyHeight(type);
  for (const Solid& solid : solids) {
    if (solid.z_min < body_top && solid.footprintOverlapsDisc(position, radius)) return &solid;
  }
  return nullptr;
}

bool convexQuadContains(const std::array<Eigen::Vector2d, 4>& corners,
                        const Eigen::Vector2d& point) {
  for (std::size_t k = 0; k < 4; ++k) {
    const Eigen::Vector2d edge = corners[(k + 1) % 4] - corners[k], to = point - corners[k];
    if (edge.x() * to.y() - edge.y() * to.x() < 0.0) return false;
  }
  return true;
}

void makeCounterClockwise(std::array<Eigen::Vector2d, 4>& corners) {
  const Eigen::Vector2d first = corners[1] - corners[0], second = corners[2] - corners[1];
  if (first.x() * second.y() - first.y() * second.x() < 0.0)
    std::reverse(corners.begin(), corners.end());
}

}  // namespace ugvmav::world
