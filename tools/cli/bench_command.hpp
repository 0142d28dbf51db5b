// `ugvmav bench rays`: ray-casting throughput of each backend on a scene's sensor workload;
// `ugvmav bench mapping`: map update and frontier extraction times.
#pragma once

#include <string>
#include <vector>

#include "tools/cli/command.hpp"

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

/// Options of `ugvmav bench allocate`.
struct BenchAllocateOptions {
  std::vector<std::string> scene_files;  ///< scenes for recorded instances
  int instances = 50;                    ///< random instances per size
  bool json = false;
};

/// Prints IP and greedy solve times (median, p95) and the greedy/IP objective ratio on random
/// instances of 2-12 agents x 20-200 candidates and on instances built from mapped scenes, and
/// the distance-field time for 12 agents on a 40 m x 40 m office.
int runBenchAllocate(const BenchAllocateOptions& options);

/// Options of `ugvmav bench run`.
struct BenchRunOptions {
  std::vector<std::string> scene_files;  ///< default: the shipped office scenes
  double max_sim_time = 1800.0;          ///< s of simulation per run at most
  bool json = false;
};

/// Runs a whole exploration of each scene (all sensors with noise, the IP, no video) pinned to
/// one core and on all cores, and prints the real-time factors and whether it completed.
int runBenchRun(const BenchRunOptions& options);

/// Options of `ugvmav bench render`.
struct BenchRenderOptions {
  std::vector<std::string> scene_files;  ///< default: every shipped scene
  double seconds = 2.0;                  ///< per camera
  int egl_device = -1;                   ///< -1: UGVMAV_EGL_DEVICE, else automatic
  bool json = false;
};

/// Prints the frames per second (render + read-back of colour and depth) of each camera of each
/// scene's first MAV (front, down) and first UGV (kinect), and of a plain 200-box scene's front
/// camera, and the device used.
int runBenchRender(const BenchRenderOptions& options);

/// Options of `ugvmav bench study`.
struct BenchStudyOptions {
  std::string scene_file;      ///< the study's one scene (its own robots)
  double max_sim_time = 60.0;  ///< s of simulation per run
  int workers = 0;             ///< the pool's size (0: all cores)
  bool keep = false;           ///< keep the temporary study folders
  bool json = false;
  /// A study plan to project instead: one sample run per cell (scene x fleet size, x arm with
  /// `all_arms`) and the plan's wall time projected from their costs.
  std::string protocol;
  bool all_arms = false;
};

/// Runs a fixed small study (2 x max(workers, 2) seeds of one scene) on one worker, then on
/// `workers`, in a temporary folder; prints both wall times, the speed-up and whether the
/// results (all but timing.*) are identical; exit code 1 when they differ. With `protocol`:
/// runs the plan's first run of each cell on `workers` (the threads per run as `ugvmav study`
/// gives them) and prints each sample's cost and the plan's projected wall time: the samples'
/// pool wall time, shared over the cells by their runs' wall times, times each cell's runs.
int runBenchStudy(const BenchStudyOptions& options);

/// Options of `ugvmav bench startup`.
struct BenchStartupOptions {
  std::string scene_file;  ///< the scene for check and the run
  int repeats = 20;        ///< starts of each command (after one warm-up start)
  bool json = false;
};

/// Starts `ugvmav --help`, `ugvmav check SCENE` and a run of one iteration as fresh processes
/// `repeats` times each, in shuffled rounds with /bin/true (the floor of starting a process),
/// measures a run's set-up (scene, world, robots, maps) in this process, and prints the median
/// wall-clock and CPU times in ms against the floor and the 50 ms goal.
int runBenchStartup(const BenchStartupOptions& options);

/// Prints, per scene and a synthetic 40 m x 40 m office, the grid update time per scan, the
/// frontier extraction time per planning iteration and the cloud processing time.
int runBenchMapping(const BenchMappingOptions& options);

/// Adds `ugvmav bench` and its subcommands (rays, mapping, run, allocate, render, study,
/// startup) with
/// their options to `app`, and each subcommand to `commands`.
void registerBench(CLI::App& app, Commands& commands);

}  // namespace ugvmav::tools
