// The settings of the scene file's `robots:` section (in its mapping form: `robots.ugv`,
// `robots.mav`, `robots.follower`, `robots.wait_limit`), read into the fleet's settings with
// FILE:LINE messages (docs/scenes.md lists the keys).
#pragma once

#include "robots/fleet.hpp"
#include "world/scene.hpp"
#include "world/settings.hpp"

namespace ugvmav::robots {

/// The keys of the `robots:` section (beside `fleet`, the robot list).
const world::KeyTable<FleetParams>& fleetKeys();

/// `defaults` with the scene's robot settings applied. Throws world::SceneError with one
/// FILE:LINE diagnostic per problem (unknown keys first).
FleetParams readFleetParams(const world::Scene& scene, const FleetParams& defaults = {});

}  // namespace ugvmav::robots
