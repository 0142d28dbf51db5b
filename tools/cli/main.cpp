// `ugvmav`: the command-line front end. Exit codes: 0 ok, 1 the run failed, 2 bad input.
#include <malloc.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <opencv2/core/utility.hpp>

#include "tools/cli/allocate_command.hpp"
#include "tools/cli/bench_command.hpp"
#include "tools/cli/cli_common.hpp"
#include "tools/cli/drive_command.hpp"
#include "tools/cli/keys_command.hpp"
#include "tools/cli/map_command.hpp"
#include "tools/cli/render_command.hpp"
#include "tools/cli/run_command.hpp"
#include "tools/cli/scene_summary.hpp"
#include "tools/cli/sense_command.hpp"
#include "tools/cli/study_command.hpp"
#include "tools/cli/topdown.hpp"
#include "world/atomic_file.hpp"
#include "world/world.hpp"

namespace {

using namespace ugvmav;
using tools::InputError;

int runCheck(const std::string& scene_file, bool json, double resolution) {
  const tools::LoadedScene loaded = tools::loadScene(scene_file);
  const world::GroundTruth truth = tools::groundTruth(loaded, resolution);
  if (json) {
    std::cout << tools::sceneSummaryJson(loaded.scene, truth).dump(2) << "\n";
  } else {
    std::cout << tools::sceneSummaryText(loaded.scene, truth) << "\n";
  }
  return tools::kExitOk;
}

int runTopDown(const std::string& scene_file, const std::string& out_file, double resolution) {
  const std::filesystem::path out(out_file);
  if (out.extension() != ".png") {
    throw InputError("--out: the picture is a PNG file; name it *.png (" + out_file + ")");
  }
  const std::filesystem::path directory = out.has_parent_path() ? out.parent_path() : ".";
  std::error_code error;
  if (!std::filesystem::is_directory(directory, error)) {
    throw InputError("--out: directory " + directory.string() + " does not exist");
  }
  if (::access(directory.c_str(), W_OK) != 0) {
    throw InputError("--out: directory " + directory.string() + " is not writable");
  }
  if (std::filesystem::is_directory(out, error))
    throw InputError("--out: " + out_file + " is a directory");
  const tools::LoadedScene loaded = tools::loadScene(scene_file);
  // Validates --res (and its cell cap) the same way as check.
  const world::GroundTruthParams params = tools::groundTruth(loaded, resolution).params();
  std::string png;
  try {
    png = tools::topDownPng(loaded.scene, params);
  } catch (const std::invalid_argument& too_large) {
    throw InputError(std::string("--res: ") + too_large.what());
  }
  world::writeFileAtomically(out, png);
  return tools::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  // One computing thread per process (results never depend on it; studies run processes in
  // parallel): OpenCV's own thread pool would only add contention.
  cv::setNumThreads(0);
  // Keep large buffers (the per-iteration planning grids) in the heap instead of fresh mmaps:
  // on this kind of VM each page fault of a fresh mapping costs more than the work on it.
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  CLI::App app{
      "ugvmav: heterogeneous UGV-MAV exploration testbed (Bullet physics, IP frontier allocation)"};
  app.require_subcommand(1);

  std::string scene_file;
  bool json = false;
  double resolution = 0.05;
  std::string out_file;

  CLI::App* check = app.add_subcommand(
      "check", "Validate a scene file and summarise it (size, objects, robots, F and A areas)");
  check->add_option("scene", scene_file, "Scene file (YAML)")->required();
  check->add_flag("--json", json, "Print the summary as a JSON object");
  check->add_option("--res", resolution, "Ground-truth cell size in m")->capture_default_str();

  CLI::App* topdown =
      app.add_subcommand("topdown", "Draw the scene's ground truth from above as a PNG");
  topdown->add_option("scene", scene_file, "Scene file (YAML)")->required();
  topdown->add_option("--out", out_file, "Output PNG file")->required();
  topdown->add_option("--res", resolution, "Metres per pixel")->capture_default_str();

  tools::RunOptions run_options;
  CLI::App* run = app.add_subcommand(
      "run", "Explore a scene headlessly with the whole fleet and write the results into a folder");
  run->add_option("scene", run_options.scene_file, "Scene file (YAML)")->required();
  run->add_option("--allocator", run_options.allocator, "ip or greedy")->capture_default_str();
  run->add_option("--seed", run_options.seed, "Master seed (default: the scene's)");
  run->add_option("--out", run_options.out,
                  "Output folder (default: out/<scene>-<allocator>-<seed>/)");
  run->add_option("--max-sim-time", run_options.max_sim_time, "Simulated seconds at most")
      ->capture_default_str();
  run->add_option("--set", run_options.set,
                  "Override a scene key: key=value (e.g. planner.replan=on_arrival); repeatable");
  run->add_flag("--dump-instances", run_options.dump_instances,
                "Write each allocation's instance, CPLEX LP model and solution into instances/");
  run->add_option("--snapshots", run_options.snapshots,
                  "Write a picture every this many planning iterations into snapshots/ (0: none)")
      ->capture_default_str();
  run->add_flag("--video", run_options.video, "Also write the snapshots as video.avi (MJPG)");
  run->add_flag("--quiet", run_options.quiet, "Print nothing but errors");
  run->add_option("--record-camera", run_options.record_camera,
                  "NAME[:front|down|kinect]: write the robot's camera stream into camera/ at the "
                  "camera's rate (with --video also camera.avi)");
  run->add_option("--egl-device", run_options.egl_device,
                  "EGL device index for --record-camera (default: UGVMAV_EGL_DEVICE, else the "
                  "first GPU, else Mesa llvmpipe)");
  run->add_option("--raycaster", run_options.raycaster,
                  "Ray-casting backend: bullet or embree (default: embree where built)");

  tools::StudyOptions study_options;
  CLI::App* study = app.add_subcommand(
      "study", "Run a study plan: many `ugvmav run`s over a grid, results.csv and report.md");
  study->add_option("plan", study_options.plan_file, "Study plan (YAML, docs/studies.md)")
      ->required();
  study->add_option("--workers", study_options.workers, "Runs at a time (default: all cores)");
  study->add_option("--out", study_options.out, "Study folder (default: out/study-<name>/)");
  study->add_flag("--resume", study_options.resume, "Skip runs whose summary.json is complete");
  study->add_flag("--quiet", study_options.quiet, "No progress lines on stderr");
  study->add_option("--emit-jobs", study_options.emit_jobs,
                    "Write one shell command per run into this file (for GNU parallel or "
                    "Slurm) and run nothing");
  study->add_option("--collect", study_options.collect,
                    "Gather an existing study folder into results.csv and report.md");

  tools::SenseOptions sense_options;
  CLI::App* sense = app.add_subcommand("sense", "Print one measurement of one sensor of one robot");
  sense->add_option("scene", sense_options.scene_file, "Scene file (YAML)")->required();
  sense->add_option("--robot", sense_options.robot, "Robot name")->required();
  sense->add_option("--sensor", sense_options.sensor, "lrf or marker (UGV), sonar or depth (MAV)")
      ->required();
  sense->add_option("--pose", sense_options.pose,
                    "Place the robot body at x,y,yaw_deg[,z] first (z: floor for a UGV, flight "
                    "altitude for a MAV)");
  sense->add_option("--noise", sense_options.noise, "on or off")->capture_default_str();
  sense->add_option("--format", sense_options.format, "json or csv")->capture_default_str();
  sense->add_option("--raycaster", sense_options.raycaster,
                    "bullet or embree (default: embree where built)");
  sense->add_option("--target", sense_options.target,
                    "marker: the MAV to look for (default: the UGV's partner)");
  sense->add_option("--seed", sense_options.seed, "Master seed (default: the scene's)");

  tools::RenderOptions render_options;
  CLI::App* render = app.add_subcommand(
      "render",
      "Render a robot's camera offscreen (EGL): rgb_NNNN.png, depth_NNNN.png (16-bit mm), "
      "camera_info_NNNN.json");
  render->add_option("scene", render_options.scene_file, "Scene file (YAML)")->required();
  render->add_option("--robot", render_options.robot, "Robot name")->required();
  render->add_option("--camera", render_options.camera,
                     "front or down (MAV), kinect (UGV) [default: front for a MAV, kinect for a "
                     "UGV]");
  render->add_option("--pose", render_options.pose,
                     "Place the robot body at x,y,yaw_deg[,z] first (z: the body height, 0 for a "
                     "UGV on the floor, the body centre of a MAV, default 1.5)");
  render->add_option("--out", render_options.out, "Output directory")->required();
  render->add_option("--frames", render_options.frames, "Frames to render, numbered from 0000")
      ->capture_default_str();
  render->add_option("--rate", render_options.rate,
                     "Hz between the frames' time stamps [default: the camera's rate]");
  render->add_option("--noise", render_options.noise, "on or off")->capture_default_str();
  render->add_option("--seed", render_options.seed, "Master seed (default: the scene's)");
  render->add_option("--set", render_options.set,
                     "Override a scene key: key=value (e.g. sensors.camera_front.width=320)");
  render->add_option("--egl-device", render_options.egl_device,
                     "EGL device index (default: UGVMAV_EGL_DEVICE, else the first GPU, else Mesa "
                     "llvmpipe)");
  render->add_flag("--quiet", render_options.quiet, "Print nothing but errors");
  tools::BenchRaysOptions bench_options;
  bench_options.scene_file = UGVMAV_DEFAULT_BENCH_SCENE;
  CLI::App* bench = app.add_subcommand(
      "bench", "Benchmarks that print ratios against a baseline of the same run");
  bench->require_subcommand(1);
  CLI::App* bench_rays =
      bench->add_subcommand("rays", "Ray-casting throughput of each backend on a scene's sensors");
  bench_rays->add_option("scene", bench_options.scene_file, "Scene file (YAML)")
      ->capture_default_str();
  bench_rays->add_option("--seconds", bench_options.seconds, "Seconds per backend and thread count")
      ->capture_default_str();
  bench_rays->add_flag("--json", bench_options.json, "Print the figures as JSON");

  tools::BenchMappingOptions bench_mapping_options;
  bench_mapping_options.scene_files = {UGVMAV_SCENE_DIR "/office_1.yaml",
                                       UGVMAV_SCENE_DIR "/office_2.yaml",
                                       UGVMAV_SCENE_DIR "/office_3.yaml"};
  CLI::App* bench_mapping = bench->add_subcommand(
      "mapping", "Grid update, frontier extraction and cloud processing times per scene");
  bench_mapping->add_option("scenes", bench_mapping_options.scene_files, "Scene files (YAML)")
      ->capture_default_str();
  bench_mapping
      ->add_option("--iterations", bench_mapping_options.iterations,
                   "Planning iterations timed per scene")
      ->capture_default_str();
  bench_mapping->add_flag("--json", bench_mapping_options.json, "Print the figures as JSON");
  bench_mapping->add_flag("!--no-synthetic", bench_mapping_options.synthetic,
                          "Leave out the generated 40 m x 40 m office");

  tools::BenchRunOptions bench_run_options;
  bench_run_options.scene_files = bench_mapping_options.scene_files;
  CLI::App* bench_run = bench->add_subcommand(
      "run", "Real-time factor of whole explorations of each scene, on one core and all cores");
  bench_run->add_option("scenes", bench_run_options.scene_files,
                        "Scene files (default: the shipped office scenes)");
  bench_run
      ->add_option("--max-sim-time", bench_run_options.max_sim_time,
                   "Simulated seconds per run at most")
      ->capture_default_str();
  bench_run->add_flag("--json", bench_run_options.json, "Print the figures as JSON");
  tools::BenchAllocateOptions bench_allocate_options;
  bench_allocate_options.scene_files = bench_mapping_options.scene_files;
  CLI::App* bench_allocate = bench->add_subcommand(
      "allocate", "IP and greedy allocation times and objectives; distance-field times");
  bench_allocate
      ->add_option("scenes", bench_allocate_options.scene_files,
                   "Scene files for recorded instances (YAML)")
      ->capture_default_str();
  bench_allocate
      ->add_option("--instances", bench_allocate_options.instances, "Random instances per size")
      ->capture_default_str();
  bench_allocate->add_flag("--json", bench_allocate_options.json, "Print the figures as JSON");

  tools::BenchRenderOptions bench_render_options;
  bench_render_options.scene_files = {
      UGVMAV_SCENE_DIR "/office_1.yaml", UGVMAV_SCENE_DIR "/office_2.yaml",
      UGVMAV_SCENE_DIR "/office_3.yaml", UGVMAV_SCENE_DIR "/eb_room_with_corner.yaml"};
  CLI::App* bench_render = bench->add_subcommand(
      "render", "Camera frames per second (render + read-back) per scene, against 200 boxes");
  bench_render->add_option("scenes", bench_render_options.scene_files, "Scene files (YAML)")
      ->capture_default_str();
  bench_render->add_option("--seconds", bench_render_options.seconds, "Seconds per camera")
      ->capture_default_str();
  bench_render->add_option("--egl-device", bench_render_options.egl_device,
                           "EGL device index (default: UGVMAV_EGL_DEVICE, else the first GPU, "
                           "else Mesa llvmpipe)");
  bench_render->add_flag("--json", bench_render_options.json, "Print the figures as JSON");
  tools::BenchStudyOptions bench_study_options;
  bench_study_options.scene_file = UGVMAV_SCENE_DIR "/office_1.yaml";
  CLI::App* bench_study = bench->add_subcommand(
      "study", "Speed-up of the study pool: a fixed small study on 1 worker vs all workers");
  bench_study->add_option("scene", bench_study_options.scene_file, "Scene file (YAML)")
      ->capture_default_str();
  bench_study
      ->add_option("--max-sim-time", bench_study_options.max_sim_time, "Simulated seconds per run")
      ->capture_default_str();
  bench_study->add_option("--workers", bench_study_options.workers,
                          "Workers of the parallel pool (default: all cores)");
  bench_study->add_flag("--keep", bench_study_options.keep, "Keep the temporary study folders");
  bench_study->add_flag("--json", bench_study_options.json, "Print the figures as JSON");
  tools::DriveOptions drive_options;
  CLI::App* drive =
      app.add_subcommand("drive", "Drive one robot to a goal with its controller (UGVs for now)");
  drive->add_option("scene", drive_options.scene_file, "Scene file (YAML)")->required();
  drive->add_option("--robot", drive_options.robot, "Robot name")->required();
  drive->add_option("--to", drive_options.to, "Goal x,y (m)")->required();
  drive->add_option("--via", drive_options.via, "Waypoints before the goal: x,y;x,y;...");
  drive->add_option("--out", drive_options.out, "Write the trajectory as CSV (time_s,x,y,z,yaw)");
  drive->add_option("--max-time", drive_options.max_time, "Simulated seconds at most")
      ->capture_default_str();

  tools::MapOptions map_options;
  CLI::App* map = app.add_subcommand(
      "map", "Build the maps and frontiers from every sensor of robots at given poses");
  map->add_option("scene", map_options.scene_file, "Scene file (YAML)")->required();
  map->add_option("--scan-from", map_options.scan_from,
                  "ROBOT@x,y,yaw_deg[,z]: take ROBOT's sensors there (repeatable, in order; a MAV "
                  "is active)")
      ->required()
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  map->add_option("--out", map_options.out,
                  "Output directory: map.pgm, map.yaml, aerial.pcd, frontiers.json, map.png")
      ->required();
  map->add_option("--noise", map_options.noise, "on or off")->capture_default_str();
  map->add_option("--raycaster", map_options.raycaster,
                  "Ray-casting backend: bullet or embree (default: embree where built)");
  map->add_option("--seed", map_options.seed, "Master seed (default: the scene's)");

  tools::AllocateOptions allocate_options;
  CLI::App* allocate = app.add_subcommand(
      "allocate", "Solve one allocation instance file (JSON) and print the result");
  allocate->add_option("instance", allocate_options.instance_file, "Instance file (JSON)")
      ->required();
  allocate->add_option("--allocator", allocate_options.allocator, "ip, greedy or brute")
      ->capture_default_str();
  allocate->add_option("--lp", allocate_options.lp_file,
                       "Also write the integer program in CPLEX LP format");
  allocate
      ->add_option("--node-limit", allocate_options.node_limit,
                   "Branch-and-bound nodes the IP may use before falling back to greedy")
      ->capture_default_str();

  tools::KeysOptions keys_options;
  CLI::App* keys = app.add_subcommand(
      "keys", "Print every settable scene key: type, range, unit, default, meaning");
  keys->add_flag("--markdown", keys_options.markdown,
                 "Print the Markdown tables of docs/ (with their marker comments)");
  keys->add_option("--update-docs", keys_options.update_docs,
                   "Write the tables into the marked blocks of DIR/*.md");

  if (argc == 1) {
    std::cerr << app.help();
    return tools::kExitBadInput;
  }
  if (argv[1][0] != '-' &&
      app.get_subcommands([&](const CLI::App* sub) { return sub->get_name() == argv[1]; })
          .empty()) {
    std::cerr << "ugvmav: unknown command '" << argv[1]
              << "' (commands: check, topdown, run, study, sense, map, allocate, bench, drive, "
                 "keys)\n"
              << "Run 'ugvmav --help' for usage.\n";
    return tools::kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& help) {
    return app.exit(help);
  } catch (const CLI::CallForAllHelp& help) {
    return app.exit(help);
  } catch (const CLI::ParseError& parse_error) {
    std::cerr << "ugvmav: " << parse_error.what() << "\n"
              << "Run 'ugvmav --help' or 'ugvmav COMMAND --help' for usage.\n";
    return tools::kExitBadInput;
  }

  try {
    if (check->parsed()) return runCheck(scene_file, json, resolution);
    if (topdown->parsed()) return runTopDown(scene_file, out_file, resolution);
    if (run->parsed()) return tools::runRun(run_options);
    if (study->parsed()) return tools::runStudy(study_options);
    if (sense->parsed()) return tools::runSense(sense_options);
    if (render->parsed()) return tools::runRender(render_options);
    if (bench_rays->parsed()) return tools::runBenchRays(bench_options);
    if (bench_mapping->parsed()) return tools::runBenchMapping(bench_mapping_options);
    if (bench_allocate->parsed()) return tools::runBenchAllocate(bench_allocate_options);
    if (bench_run->parsed()) return tools::runBenchRun(bench_run_options);
    if (bench_render->parsed()) return tools::runBenchRender(bench_render_options);
    if (bench_study->parsed()) return tools::runBenchStudy(bench_study_options);
    if (drive->parsed()) return tools::runDrive(drive_options);
    if (map->parsed()) return tools::runMap(map_options);
    if (allocate->parsed()) return tools::runAllocate(allocate_options);
    if (keys->parsed()) return tools::runKeys(keys_options);
  } catch (const world::SceneError& scene_error) {
    std::cerr << scene_error.what() << "\n";
    return tools::kExitBadInput;
  } catch (const InputError& input_error) {
    std::cerr << "ugvmav: " << input_error.what() << "\n";
    return tools::kExitBadInput;
  } catch (const std::exception& failure) {
    std::cerr << "ugvmav: " << failure.what() << "\n";
    return tools::kExitFailure;
  }
  return tools::kExitFailure;
}
