// `ugvmav ros`: the simulation on ROS 1 topics. The bridge is its own executable, ugvmav_ros
// (tools/ros/, built where ROS 1 is found), so that `ugvmav` itself loads no ROS library; this
// command hands its arguments to it.
#pragma once

#include "tools/cli/command.hpp"

namespace ugvmav::tools {

/// Adds `ugvmav ros` to `app` and to `commands`.
void registerRos(CLI::App& app, Commands& commands);

}  // namespace ugvmav::tools
