// Start configurations of a study's fleet sizes: UGV+MAV pairs drawn close together (within 3 m
// of the scene's first UGV) or far apart (anywhere in the world's rectangle), as the value of a
// `--set robots=[...]` override.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>

#include "world/random.hpp"
#include "world/scene.hpp"

namespace ugvmav::tools::study {

/// The centre of close starts: the scene's first UGV's position, else the middle of the world
/// rectangle (world frame, m).
Eigen::Vector2d startCentre(const world::Scene& scene);

/// One drawn UGV+MAV pair as two `robots` list entries in flow style, "ugvN" and "mavN" (the MAV
/// 0.6 m to the UGV's left, its partner), poses [x m, y m, yaw deg] with x, y to 0.01 m and the
/// yaw rounded to a whole degree. `starts` "close": the UGV uniform within 3 m of `centre`;
/// anything else ("far"): uniform in the world rectangle. `ugv_position` and `mav_position`
/// (optional) get the drawn positions (world, m, before rounding).
std::string drawPair(const world::Scene& scene, const std::string& starts,
                     const Eigen::Vector2d& centre, int pair, world::Rng& rng,
                     Eigen::Vector2d* ugv_position = nullptr,
                     Eigen::Vector2d* mav_position = nullptr);

/// Clearance a drawn robot keeps from the scene's solids beyond its footprint, m.
inline constexpr double kStartClearance = 0.1;

/// The random stream of start configuration `start` of `fleet_size` pairs in the scene file
/// named `scene_file_name` (its file name only), for the plan's `starts` kind.
world::Rng startsStream(const std::string& scene_file_name, const std::string& starts,
                        int fleet_size, int start);

/// Draws `fleet_size` pairs around startCentre(scene), pair by pair: each pair is drawn until
/// `accepts` takes the list with it beside the pairs before it (500 tries); a configuration that
/// gets stuck is drawn again from its first pair (20 restarts). Each robot drawn keeps
/// kStartClearance from the scene's solids. `accepts` gets a `robots` value
/// "[...]". Returns the accepted value, or nullopt when none was found.
std::optional<std::string> drawStartConfiguration(
    const world::Scene& scene, const std::string& starts, int fleet_size, world::Rng& rng,
    const std::function<bool(const std::string& robots)>& accepts);

}  // namespace ugvmav::tools::study
