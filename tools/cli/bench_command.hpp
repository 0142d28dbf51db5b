// `ugvmav bench rays`: ray-casting throughput of each backend on a scene's sensor workload.
#pragma once

#include <string>

namespace ugvmav::tools {

/// Options of `ugvmav bench rays`.
struct BenchRaysOptions {
  std::string scene_file;  ///< default: assets/scenes/office_3.yaml of the source tree
  double seconds = 5.0;    ///< per backend and thread count, split into 5 alternating rounds
  bool json = false;
};

/// Prints Mrays/s per backend (one core, all cores) and the Embree/Bullet ratio.
int runBenchRays(const BenchRaysOptions& options);

}  // namespace ugvmav::tools
