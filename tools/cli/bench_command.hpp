// `ugvmav bench rays`: ray-casting throughput of each backend on a scene's sensor workload;
// `ugvmav bench mapping`: map update and frontier extraction times.
#pragma once

#include <string>
#include <vector>

namespace ugvmav::tools {

/// Options of `ugvmav bench rays`.
struct BenchRaysOptions {
  std::string scene_file;  ///< default: assets/scenes/office_3.yaml of the source tree
  double seconds = 5.0;    ///< per backend and thread count, split into 5 alternating rounds
  bool json = false;
};

/// Prints Mrays/s per backend (one core, all cores) and the Embree/Bullet ratio.
int runBenchRays(const BenchRaysOptions& options);

/// Options of `ugvmav bench mapping`.
struct BenchMappingOptions {
  std::vector<std::string> scene_files;  ///< default: the shipped office scenes
  int iterations = 20;                   ///< planning iterations timed per scene
  bool synthetic = true;                 ///< also the generated 40 m x 40 m office
  bool json = false;
};

/// Prints, per scene and a synthetic 40 m x 40 m office, the grid update time per scan, the
/// frontier extraction time per planning iteration and the cloud processing time.
int runBenchMapping(const BenchMappingOptions& options);

}  // namespace ugvmav::tools
