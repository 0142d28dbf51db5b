// What `ugvmav check` reports about a scene: a one-paragraph text and a JSON object.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "world/ground_truth.hpp"
#include "world/scene.hpp"

namespace ugvmav::tools {

/// Scene-file name of a surface class ("floor", "elevated", "low_obstacle", ...).
std::string surfaceName(world::Surface surface);

/// The scene and its ground-truth areas as JSON (keys documented in docs/scenes.md).
nlohmann::json sceneSummaryJson(const world::Scene& scene, const world::GroundTruth& ground_truth);

/// The same as one paragraph of text for people.
std::string sceneSummaryText(const world::Scene& scene, const world::GroundTruth& ground_truth);

}  // namespace ugvmav::tools
