// Internal to world/: constructors of the ray-casting backends, each in its own .cpp.
#pragma once

#include <memory>

#include "world/ray_caster.hpp"
#include "world/triangle_mesh.hpp"

namespace ugvmav::world::detail {

/// Bullet's ray-triangle code (btBvhTriangleMeshShape) over the mesh; robots as meshes too.
std::unique_ptr<RayCaster> makeBulletRayCaster(const TriangleMesh& static_mesh);

#ifdef UGVMAV_HAVE_EMBREE
/// Embree 3: the mesh as static geometry, robots as dynamic geometry.
std::unique_ptr<RayCaster> makeEmbreeRayCaster(const TriangleMesh& static_mesh);
#endif

/// The triangles of a robot body in its own frame (prism of kRobotBodySides sides from z = 0 to
/// the body's height), shared by both backends so that they agree.
TriangleMesh robotBodyMesh(const RobotBody& body);

/// A hit's normal as a unit vector facing the ray's direction's origin side.
Eigen::Vector3f facingNormal(const Eigen::Vector3f& normal, const Eigen::Vector3f& direction);

}  // namespace ugvmav::world::detail
