// Workloads shared by the benchmarks: a generated 40 m x 40 m office and scan poses.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "tools/cli/cli_common.hpp"

namespace ugvmav::tools {

/// A 40 m x 40 m office floor as scene YAML: 5 x 5 rooms of 8 m with doors, two desks, a table
/// on legs and a cabinet in each, `pairs` UGV+MAV pairs (at most 6) in the south-west room.
std::string syntheticOfficeYaml(int pairs = 4);

/// That office, loaded with its default sensors.
LoadedScene syntheticOffice(int pairs = 4);

/// `count` scan poses (x, y, yaw in m and rad): free floor cells with room around them, drawn
/// with a seeded generator, ordered by distance from the scene's first robot.
std::vector<Eigen::Vector3d> scanPoses(const LoadedScene& loaded, std::size_t count);

}  // namespace ugvmav::tools
