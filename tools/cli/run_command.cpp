// `ugvmav run`: see run_command.hpp; its outputs are written by run_outputs.hpp.
#include "tools/cli/run_command.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <utility>

#include "planner/exploration.hpp"
#include "tools/cli/camera_output.hpp"
#include "tools/cli/cli_common.hpp"
#include "tools/cli/instance_json.hpp"
#include "tools/cli/map_command.hpp"
#include "tools/cli/run_outputs.hpp"
#include "tools/cli/stop_signal.hpp"
#include "tools/cli/video_writer.hpp"
#include "world/atomic_file.hpp"
#include "world/thread_pool.hpp"

namespace ugvmav::tools {
namespace {

namespace fs = std::filesystem;

// The options that need no scene: --allocator, --max-sim-time, --snapshots.
void checkRunOptions(const RunOptions& options) {
  planner::AllocatorKind kind;
  if (!planner::allocatorNamed(options.allocator, kind))
    throw InputError("--allocator: must be ip, greedy or routes (" + options.allocator + ")");
  checkMaxSimTime(options.max_sim_time);
  if (options.threads < 0 || options.threads > 256)
    throw InputError(
        fmt::format("--threads: must be 0 (every core) or a number of threads from 1 to 256 ({})",
                    options.threads));
  if (options.snapshots < 0 || options.snapshots > 1000000)
    throw InputError(fmt::format("--snapshots: must be 0 (none) or a number of iterations ({})",
                                 options.snapshots));
}

// The robot and camera of --record-camera NAME[:camera] (nullptr without it); --egl-device
// without it is an InputError.
const world::RobotSpec* recordedCamera(const RunOptions& options, const world::Scene& scene,
                                       sensors::CameraKind* kind) {
  if (options.record_camera.empty()) {
    if (options.egl_device != -1) throw InputError("--egl-device: only used with --record-camera");
    return nullptr;
  }
  const std::size_t colon = options.record_camera.find(':');
  const std::string name = options.record_camera.substr(0, colon);
  const world::RobotSpec* robot = scene.findRobot(name);
  if (robot == nullptr)
    throw InputError("--record-camera: '" + name + "' is not a robot of " + options.scene_file);
  const bool ugv = robot->type == world::RobotType::Ugv;
  *kind = ugv ? sensors::CameraKind::Kinect : sensors::CameraKind::Front;
  if (colon != std::string::npos) {
    const std::string camera_name = options.record_camera.substr(colon + 1);
    const auto parsed = sensors::parseCameraKind(camera_name);
    if (!parsed)
      throw InputError("--record-camera: the camera must be front, down or kinect (" + camera_name +
                       ")");
    *kind = *parsed;
  }
  if ((*kind == sensors::CameraKind::Kinect) != ugv) {
    throw InputError(fmt::format(
        "--record-camera: {} is a {} and has no {} camera (MAVs carry front and down, UGVs "
        "kinect)",
        name, world::toString(robot->type), sensors::toString(*kind)));
  }
  return robot;
}

// Writes a snapshot every --snapshots iterations (each one for --video) into snapshots/ and,
// with --dump-instances, each allocation's instance, LP model and solution into instances/.
class IterationOutputs {
 public:
  IterationOutputs(const RunOptions& options, const planner::PlannerConfig& config,
                   const planner::Exploration& exploration, const fs::path& out)
      : options_(options),
        config_(config),
        exploration_(exploration),
        snapshots_(out / "snapshots"),
        instances_(out / "instances") {
    if (options.snapshots > 0 || options.video) fs::create_directories(snapshots_);
    stops_.assign(exploration.fleet().agents().size(), 0);
    if (options.dump_instances) fs::create_directories(instances_);
  }

  void write(const planner::IterationRecord& record, const planner::AllocationInstance& instance,
             const planner::Allocation& allocation, const planner::FrontierSet& frontiers) {
    const std::string number = fmt::format("{:04d}", record.index);
    const int every = options_.snapshots > 0 ? options_.snapshots : 1;
    if ((options_.snapshots > 0 || options_.video) && record.index % every == 0) {
      const fs::path frame = snapshots_ / (number + ".png");
      world::writeFileAtomically(frame, snapshotPng(exploration_, frontiers, instance, allocation,
                                                    config_.teams.distributed, stops_));
      frames_.push_back(frame);
      stops_.clear();
      for (const auto& agent : exploration_.fleet().agents())
        stops_.push_back(agent->state().safety_stops);
    }
    if (options_.dump_instances && !instance.targets.empty()) {
      world::writeFileAtomically(instances_ / (number + ".json"),
                                 instanceJson(instance).dump(2) + "\n");
      planner::solveIp(instance, config_.ip, (instances_ / (number + ".lp")).string());
      nlohmann::json solution = allocationJson(instance, allocation);
      solution["objective"] = planner::objective(instance, allocation);
      solution["status"] = allocation.status;
      solution["held_back"] = record.held_back;
      world::writeFileAtomically(instances_ / (number + ".solution.json"), solution.dump(2) + "\n");
    }
  }

  /// The snapshot pictures written so far, in order.
  const std::vector<fs::path>& frames() const { return frames_; }
  const std::vector<int>& stops() const { return stops_; }

 private:
  const RunOptions& options_;
  const planner::PlannerConfig& config_;
  const planner::Exploration& exploration_;
  fs::path snapshots_, instances_;
  std::vector<fs::path> frames_;
  /// Each agent's safety stops at the previous snapshot (robots stopped since are marked).
  std::vector<int> stops_;
};

// The progress line on stderr: rewritten in place on a terminal, else every 60 s of simulation.
class Progress {
 public:
  Progress(const planner::Exploration& exploration, bool quiet,
           std::chrono::steady_clock::time_point wall_start)
      : exploration_(exploration),
        quiet_(quiet),
        terminal_(::isatty(STDERR_FILENO) != 0),
        wall_start_(wall_start) {}

  void update() {
    if (quiet_) return;
    const double sim = exploration_.simTime();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
    const int iteration = static_cast<int>(exploration_.iterations().size());
    if (terminal_) {
      const double coverage = exploration_.coverageF();
      std::cerr << fmt::format(
                       "\r{:7.1f} s sim  {:6.1f}x real time  coverage F {:5.1f} %  "
                       "iteration {}   ",
                       sim, wall > 0 ? sim / wall : 0.0, 100.0 * coverage, iteration)
                << std::flush;
    } else if (sim - last_log_ >= 60.0 - 1e-9) {
      last_log_ = sim;
      const double coverage = exploration_.coverageF();
      std::cerr << fmt::format(
          "ugvmav run: {:.0f} s sim, {:.1f}x real time, coverage F {:.1f} %, "
          "iteration {}\n",
          sim, wall > 0 ? sim / wall : 0.0, 100.0 * coverage, iteration);
    }
  }

  /// Ends the line rewritten in place.
  void finish() const {
    if (terminal_ && !quiet_) std::cerr << "\n";
  }

 private:
  const planner::Exploration& exploration_;
  bool quiet_, terminal_;
  std::chrono::steady_clock::time_point wall_start_;
  double last_log_ = 0.0;
};

// Writes the maps, the aerial cloud, the CSV files, final.png, video.avi (--video) and last
// summary.json, with the camera recording's entry (--record-camera), into `out`.
void writeRunOutputs(const RunOptions& options, const planner::Exploration& exploration,
                     const planner::PlannerConfig& config,
                     const IterationOutputs& iteration_outputs, CameraRecorder* recorder,
                     nlohmann::json summary, const fs::path& out) {
  exploration.map().grid().writeMapServer(out / "map");
  exploration.map().aerial().writePcd(out / "aerial.pcd");
  world::writeFileAtomically(out / "iterations.csv", iterationsCsv(exploration));
  world::writeFileAtomically(out / "trajectories.csv", trajectoriesCsv(exploration));
  world::writeFileAtomically(
      out / "final.png", snapshotPng(exploration, exploration.lastFrontiers(),
                                     planner::AllocationInstance{}, {}, config.teams.distributed,
                                     iteration_outputs.stops()));
  if (options.video && !iteration_outputs.frames().empty())
    writeSnapshotVideo(iteration_outputs.frames(), out / "video.avi");
  if (recorder != nullptr) summary["camera_recording"] = recorder->finish();
  world::writeFileAtomically(out / "summary.json", summary.dump(2) + "\n");
}

}  // namespace

int runRun(const RunOptions& options, RunExtension* extension) {
  checkRunOptions(options);
  const world::RayCasterBackend backend = rayCasterBackend(options.raycaster);
  // From here on SIGINT / SIGTERM end the run with its outputs written (a signal before the
  // loop starts ends it at once), until summary.json is written.
  const StopSignal stop;
  LoadedScene loaded = loadScene(options.scene_file, options.set);
  const robots::FleetParams& fleet_params = loaded.fleet;
  if (options.seed) loaded.scene.seed = *options.seed;
  const std::uint64_t seed = loaded.scene.seed;
  const fs::path out =
      options.out.empty()
          ? fs::path("out") / fmt::format("{}-{}-{}", loaded.scene.name, options.allocator, seed)
          : fs::path(options.out);
  checkOutputDirectory(out);
  if (extension != nullptr) extension->check(loaded);
  // --record-camera NAME[:camera]: checked, and the renderer opened, before anything is written.
  sensors::CameraKind camera_kind = sensors::CameraKind::Front;
  const world::RobotSpec* camera_robot = recordedCamera(options, loaded.scene, &camera_kind);
  std::unique_ptr<world::Renderer> renderer;
  if (camera_robot != nullptr)
    renderer = openRenderer(loaded.scene, options.egl_device, "ugvmav run", options.quiet);
  planner::PlannerConfig config = loaded.planner;
  planner::allocatorNamed(options.allocator, config.exploration.allocator);
  config.exploration.max_sim_time = options.max_sim_time;

  const auto wall_start = std::chrono::steady_clock::now();
  // A setting that only the fleet or the loop can check (a sensor rate that does not divide the
  // physics rate) is bad input too.
  std::unique_ptr<planner::Exploration> built;
  try {
    built = std::make_unique<planner::Exploration>(loaded.scene, loaded.sensors, config,
                                                   fleet_params, backend);
  } catch (const std::invalid_argument& invalid) {
    throw InputError(options.scene_file + ": " + invalid.what());
  }
  planner::Exploration& exploration = *built;
  exploration.setThreads(options.threads > 0 ? options.threads : world::availableCores());
  // The video plugin is loaded before anything is written, so that a missing one stops the run
  // at once.
  if (options.video) VideoWriter::requirePlugin();
  fs::create_directories(out);
  IterationOutputs iteration_outputs(options, config, exploration, out);
  exploration.onIteration(
      [&](const planner::IterationRecord& record, const planner::AllocationInstance& instance,
          const planner::Allocation& allocation, const planner::FrontierSet& frontiers) {
        iteration_outputs.write(record, instance, allocation, frontiers);
      });
  std::unique_ptr<CameraRecorder> recorder;
  if (camera_robot != nullptr) {
    recorder = std::make_unique<CameraRecorder>(loaded, *camera_robot, camera_kind, *renderer,
                                                exploration, out, options.video, seed);
    if (extension != nullptr) {
      extension->recordingCamera(*camera_robot, camera_kind);
      recorder->onFrame([extension](const world::RenderedFrame& frame,
                                    const world::CameraIntrinsics& intrinsics,
                                    const CameraFrameInfo& info) {
        extension->cameraFrame(frame, intrinsics, info);
      });
    }
  }
  if (extension != nullptr) extension->attach(exploration, loaded);
  std::function<void()> after_step;
  if (recorder || extension != nullptr) {
    after_step = [&recorder, extension] {
      if (recorder) recorder->afterStep();
      if (extension != nullptr) extension->afterStep();
    };
  }
  Progress progress(exploration, options.quiet, wall_start);
  const planner::StopReason reason = exploration.run(
      [] { return StopSignal::requested(); }, [&progress] { progress.update(); }, after_step);
  progress.finish();
  const double wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  const planner::ExplorationMetrics metrics = exploration.metrics();
  const RunDescription description{options.scene_file,   options.allocator,          seed,
                                   options.max_sim_time, fleet_params.drift.enabled, reason,
                                   wall_seconds};
  nlohmann::json summary = runSummary(exploration, metrics, loaded.scene, config, description);
  if (extension != nullptr) extension->finish(summary);
  if (!options.quiet) warnWorseMetisSplits(metrics);
  writeRunOutputs(options, exploration, config, iteration_outputs, recorder.get(),
                  std::move(summary), out);
  if (!options.quiet) {
    std::cout << fmt::format(
        "{} {}: {} after {:.1f} s sim ({} iterations, {:.1f} s wall, {:.0f}x real time); coverage "
        "F {:.1f} %, A {:.1f} %; distance {:.1f} m; wrote {}\n",
        loaded.scene.name, options.allocator, planner::toString(reason), metrics.sim_time,
        metrics.iterations, wall_seconds, wall_seconds > 0 ? metrics.sim_time / wall_seconds : 0.0,
        100.0 * metrics.quality.coverage_F, 100.0 * metrics.quality.coverage_A,
        metrics.distance_total, out.string());
  }
  return kExitOk;
}

void addRunOptions(CLI::App* run, RunOptions* options) {
  run->add_option("scene", options->scene_file, "Scene file (YAML)")->required();
  run->add_option("--allocator", options->allocator, "ip, greedy or routes")->capture_default_str();
  run->add_option("--seed", options->seed, "Master seed (default: the scene's)");
  run->add_option("--out", options->out,
                  "Output folder (default: out/<scene>-<allocator>-<seed>/)");
  run->add_option("--max-sim-time", options->max_sim_time, "Simulated seconds at most")
      ->capture_default_str();
  run->add_option("--set", options->set,
                  "Override a scene key: key=value (e.g. planner.replan=on_arrival); repeatable");
  run->add_flag("--dump-instances", options->dump_instances,
                "Write each allocation's instance, CPLEX LP model and solution into instances/");
  run->add_option("--snapshots", options->snapshots,
                  "Write a picture every this many planning iterations into snapshots/ (0: none)")
      ->capture_default_str();
  run->add_flag("--video", options->video, "Also write the snapshots as video.avi (MJPG)");
  run->add_flag("--quiet", options->quiet, "Print nothing but errors");
  run->add_option("--record-camera", options->record_camera,
                  "NAME[:front|down|kinect]: write the robot's camera stream into camera/ at the "
                  "camera's rate (with --video also camera.avi)");
  run->add_option("--egl-device", options->egl_device,
                  "EGL device index for --record-camera (default: UGVMAV_EGL_DEVICE, else the "
                  "first GPU, else Mesa llvmpipe)");
  run->add_option("--threads", options->threads,
                  "Threads the robots' sensors measure on, the maps integrating on one of "
                  "their own beside (0: every core; the results are the same on any number)")
      ->capture_default_str();
  run->add_option("--raycaster", options->raycaster,
                  "Ray-casting backend: bullet or embree (default: embree where built)");
}

void registerRun(CLI::App& app, Commands& commands) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* run = app.add_subcommand(
      "run", "Explore a scene headlessly with the whole fleet and write the results into a folder");
  addRunOptions(run, options.get());
  commands.push_back({run, [options] { return runRun(*options); }});
}

}  // namespace ugvmav::tools
