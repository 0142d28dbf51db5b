// Top-down picture of a scene's ground truth: walls, free floor F, elevated area A, unmappable
// low obstacles, robots with their headings, and a legend.
#pragma once

#include <string>

#include "world/ground_truth.hpp"
#include "world/scene.hpp"

namespace ugvmav::tools {

/// Largest picture side `topDownPng` draws, pixels.
inline constexpr int kMaxTopDownPixels = 16384;

/// PNG bytes of the ground truth seen from above, one pixel per `resolution` m, north up.
/// The grid covers the world plus its outer walls.
std::string topDownPng(const world::Scene& scene, const world::GroundTruthParams& params);

}  // namespace ugvmav::tools
