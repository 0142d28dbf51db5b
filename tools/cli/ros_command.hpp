// `ugvmav ros`: the simulation on ROS 1 topics. The bridge is its own executable, ugvmav_ros
// (tools/ros/, built where ROS 1 is found), so that `ugvmav` itself loads no ROS library; this
// command hands its arguments to it.
#pragma once

#include "tools/cli/command.hpp"

namespace ugvmav::tools {

/// Adds `ugvmav ros` to `app` and to `commands`.
void registerRos(CLI::App& app, Commands& commands);

/// Adds `ugvmav bench ros` (the bridge's throughput: tools/ros/bench_ros.py) to `bench` and to
/// `commands`.
void registerBenchRos(CLI::App* bench, Commands& commands);

}  // namespace ugvmav::tools
