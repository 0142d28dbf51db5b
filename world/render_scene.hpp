// Internal to ugvmav_render (included only by its .cpp files): what the renderer draws, as
// vertex arrays: the static world and the robots' prisms, each face with its normal, texture
// coordinates and material (the layer of the texture array, world/textures.hpp).
#pragma once

#include <utility>
#include <vector>

#include "world/renderer.hpp"
#include "world/scene.hpp"

namespace ugvmav::world::detail {

/// One vertex as the shaders read it: position (m, world frame), unit normal, and (u, v, texture
/// layer) with u, v in texture repeats.
struct Vertex {
  float position[3];
  float normal[3];
  float texcoord[3];
};

/// The static world as vertices, three per triangle (faces are flat-shaded and textured on their
/// own), in the triangle order of staticWorldMesh, the floor's triangles last.
std::vector<Vertex> staticVertices(const Scene& scene);

/// The robots' prisms in the world frame, robot after robot; `ranges` gets (first vertex, count)
/// per robot.
std::vector<Vertex> robotVertices(const std::vector<RenderRobot>& robots,
                                  std::vector<std::pair<int, int>>& ranges);

}  // namespace ugvmav::world::detail
