// Static world geometry as solid primitives (boxes and vertical cylinders), derived once from a
// Scene. Physics, ground truth, pictures and (later) ray casting all build from this one list.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "world/scene.hpp"

namespace ugvmav::world {

/// Shape of a solid: a yawed box or a vertical cylinder.
enum class SolidShape { Box, Cylinder };

/// What a solid comes from, with `source_index` into the scene's list of that kind.
enum class SolidSource { OuterWall, Wall, MapCells, Object };

/// One static solid. Footprint in the floor plane (m, rad), vertical extent z_min..z_max (m).
struct Solid {
  SolidShape shape = SolidShape::Box;
  SolidSource source = SolidSource::Object;
  int source_index = -1;  ///< index into Scene::walls / Scene::objects; -1 otherwise
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double yaw = 0.0;                                     ///< rad, box only
  Eigen::Vector2d half_size = Eigen::Vector2d::Zero();  ///< box half extents in its own frame, m
  double radius = 0.0;                                  ///< cylinder, m
  double z_min = 0.0;
  double z_max = 0.0;

  /// True when the point (world frame, m) lies inside the footprint.
  bool footprintContains(const Eigen::Vector2d& point) const;
  /// True when a disc (world frame, m) overlaps the footprint by more than `tolerance` m.
  bool footprintOverlapsDisc(const Eigen::Vector2d& disc_center, double disc_radius,
                             double tolerance = 1e-9) const;
  /// Axis-aligned bounds of the footprint, world frame, m.
  void footprintBounds(Eigen::Vector2d& lower, Eigen::Vector2d& upper) const;
  /// Distance (m) from a point (world frame) to the solid's surface; from inside, to the
  /// nearest face.
  double surfaceDistance(const Eigen::Vector3d& point) const;
};

/// Distance (m) from a point (world frame) to the nearest surface of the world: the floor plane
/// z = 0 or one of the solids.
double distanceToSurfaces(const std::vector<Solid>& solids, const Eigen::Vector3d& point);

/// Whether `point` lies in the convex quadrilateral `corners` (floor plane, m, counter-clockwise),
/// its edges included.
bool convexQuadContains(const std::array<Eigen::Vector2d, 4>& corners,
                        const Eigen::Vector2d& point);

/// Puts a convex quadrilateral's corners (floor plane) in counter-clockwise order: reverses them
/// when they turn clockwise.
void makeCounterClockwise(std::array<Eigen::Vector2d, 4>& corners);

/// All static solids of a scene except the floor (the plane z = 0 under the whole world):
/// outer walls just outside the bounds, inner walls (centred on their segment, extended by half
/// the thickness at each end so corners close), map-image cells that are not free (occupied and
/// unknown, merged into rectangles), and objects (a desk on legs gives a top and four legs).
std::vector<Solid> sceneSolids(const Scene& scene);

/// The solids of one scene object (what sceneSolids gives for it).
std::vector<Solid> objectSolids(const SceneObject& object, int object_index);

/// The first of `solids` that a robot of `type` standing at `position` (world, m) would touch
/// with its footprint grown by `clearance` (m): a solid below the top of its body whose
/// footprint overlaps the disc. nullptr when it stands clear (a table top above it does not
/// count).
const Solid* solidAtStart(const std::vector<Solid>& solids, const Eigen::Vector2d& position,
                          RobotType type, double clearance = 0.0);

}  // namespace ugvmav::world
