#include "tools/cli/map_command.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "sensors/frames.hpp"
#include "sensors/mounts.hpp"
#include "tools/cli/picture_png.hpp"
#include "world/atomic_file.hpp"

namespace ugvmav::tools {
namespace {

struct ScanFrom {
  const world::RobotSpec* robot = nullptr;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
};

ScanFrom parseScanFrom(const std::string& text, const LoadedScene& loaded,
                       const std::string& scene_file) {
  const std::size_t at = text.find('@');
  if (at == std::string::npos || at == 0) {
    throw InputError("--scan-from: must be ROBOT@x,y,yaw_deg (" + text + ")");
  }
  ScanFrom scan;
  const std::string name = text.substr(0, at);
  scan.robot = loaded.scene.findRobot(name);
  if (scan.robot == nullptr)
    throw InputError("--scan-from: '" + name + "' is not a robot of " + scene_file);
  const std::vector<double> values = parseNumbers(text.substr(at + 1), "--scan-from", 3, 4,
                                                  "ROBOT@x,y,yaw_deg[,z] in m and degrees");
  const world::Scene& scene = loaded.scene;
  if (values[0] < scene.bounds_min.x() || values[0] > scene.bounds_max.x() ||
      values[1] < scene.bounds_min.y() || values[1] > scene.bounds_max.y()) {
    throw InputError(
        fmt::format("--scan-from: {}: ({}, {}) lies outside the world [{}, {}] x [{}, {}]", text,
                    values[0], values[1], scene.bounds_min.x(), scene.bounds_max.x(),
                    scene.bounds_min.y(), scene.bounds_max.y()));
  }
  const bool ugv = scan.robot->type == world::RobotType::Ugv;
  const double z = values.size() == 4 ? values[3] : (ugv ? 0.0 : world::kDefaultFlightAltitude);
  if (values.size() == 4 && (z < 0.0 || z > 10.0))
    throw InputError(fmt::format("--scan-from: {}: z must be in [0, 10] m", text));
  scan.X_WB = sensors::planarPose(values[0], values[1], z, values[2] * M_PI / 180.0);
  return scan;
}

nlohmann::json frontiersJson(const planner::FrontierSet& frontiers) {
  nlohmann::json list = nlohmann::json::array();
  for (const planner::Candidate& candidate : frontiers.all()) {
    list.push_back({{"kind", planner::toString(candidate.kind)},
                    {"x", candidate.position.x()},
                    {"y", candidate.position.y()},
                    {"yaw", candidate.yaw},
                    {"gain", candidate.gain}});
  }
  return list;
}

}  // namespace

void checkOutputDirectory(const std::filesystem::path& out) {
  std::error_code error;
  if (std::filesystem::exists(out, error) && !std::filesystem::is_directory(out, error))
    throw InputError("--out: " + out.string() + " exists and is not a directory");
  std::filesystem::path existing = out;
  while (!existing.empty() && !std::filesystem::exists(existing, error)) {
    existing = existing.has_parent_path() && existing.parent_path() != existing
                   ? existing.parent_path()
                   : std::filesystem::path();
  }
  if (existing.empty()) existing = ".";
  if (!std::filesystem::is_directory(existing, error))
    throw InputError("--out: " + existing.string() + " is not a directory");
  if (::access(existing.c_str(), W_OK) != 0)
    throw InputError("--out: directory " + existing.string() + " is not writable");
}

planner::MappingParams mappingParams(const LoadedScene& loaded) {
  return planner::mappingForSensors(loaded.planner.mapping, loaded.sensors);
}

std::string mapPicturePng(const planner::TeamMap& map, const planner::FrontierSet& frontiers,
                          const std::vector<PictureRobot>& robots,
                          const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& pairs) {
  const planner::OccupancyGrid& grid = map.grid();
  const int scale = std::max(1, std::min(8, 1000 / std::max(grid.width(), grid.height())));
  const int width = grid.width() * scale, height = grid.height() * scale;
  cv::Mat image(height, width, CV_8UC3);
  const std::vector<char> region = map.elevatedArea();
  // BGR colours.
  const cv::Vec3b unknown(160, 160, 160), free_cell(250, 250, 250), occupied(30, 30, 30),
      elevated(80, 190, 250);
  for (int row = 0; row < grid.height(); ++row) {
    for (int column = 0; column < grid.width(); ++column) {
      const std::size_t i = static_cast<std::size_t>(row) * grid.width() + column;
      cv::Vec3b colour = unknown;
      switch (grid.state(column, row)) {
        case planner::CellState::Free:
          colour = free_cell;
          break;
        case planner::CellState::Occupied:
          colour = occupied;
          break;
        case planner::CellState::Unknown:
          break;
      }
      if (region[i]) colour = elevated;
      if (map.aerial().hasTop(column, row)) {
        // Cloud cells by height: 0.1 m light blue to 1.2 m dark violet.
        const double t = std::clamp((map.aerial().top(column, row) - 0.1) / 1.1, 0.0, 1.0);
        colour = cv::Vec3b(static_cast<uchar>(235 - 60 * t), static_cast<uchar>(200 - 170 * t),
                           static_cast<uchar>(150 - 30 * t));
      }
      const cv::Rect cell(column * scale, (grid.height() - 1 - row) * scale, scale, scale);
      image(cell).setTo(cv::Scalar(colour[0], colour[1], colour[2]));
    }
  }
  const double pixels_per_metre = scale / grid.resolution();
  auto toPixel = [&](const Eigen::Vector2d& point) {
    const Eigen::Vector2d local = (point - grid.origin()) * pixels_per_metre;
    return cv::Point2d(local.x(), height - local.y());
  };
  const cv::Scalar red(40, 40, 220), green(40, 170, 40), blue(220, 90, 30), black(0, 0, 0);
  for (const PictureRobot& robot : robots) {
    const double radius =
        world::defaultFootprintRadius(robot.mav ? world::RobotType::Mav : world::RobotType::Ugv);
    const cv::Scalar colour = robot.mav ? (robot.active ? blue : green) : black;
    const int radius_pixels = std::max(2, static_cast<int>(std::lround(radius * pixels_per_metre)));
    if (robot.team >= 0) {
      // Team colours (BGR): orange, purple, teal, yellow, pink, brown, then again.
      static const cv::Scalar team_colours[] = {{0, 140, 255}, {160, 60, 130},  {150, 150, 0},
                                                {0, 200, 230}, {180, 105, 255}, {40, 80, 140}};
      const cv::Scalar& fill = team_colours[static_cast<std::size_t>(robot.team) % 6];
      cv::circle(image, toPixel(robot.position), radius_pixels + 2, fill, cv::FILLED, cv::LINE_AA);
    }
    cv::circle(image, toPixel(robot.position), radius_pixels, colour, 2, cv::LINE_AA);
    if (robot.yielding) {
      cv::circle(image, toPixel(robot.position), radius_pixels + 5, cv::Scalar(0, 165, 255), 2,
                 cv::LINE_AA);
    }
    if (robot.stopped) {
      const cv::Point2d centre = toPixel(robot.position);
      const double half = radius_pixels + 8;
      cv::rectangle(image, centre - cv::Point2d(half, half), centre + cv::Point2d(half, half), red,
                    2, cv::LINE_AA);
    }
    const Eigen::Vector2d tip =
        robot.position + 1.5 * radius * Eigen::Vector2d(std::cos(robot.yaw), std::sin(robot.yaw));
    cv::line(image, toPixel(robot.position), toPixel(tip), colour, 2, cv::LINE_AA);
  }
  for (const auto& [from, to] : pairs)
    cv::line(image, toPixel(from), toPixel(to), cv::Scalar(200, 60, 200), 1, cv::LINE_AA);
  const double arrow = 0.5;  // m
  for (const planner::Candidate& candidate : frontiers.all()) {
    const cv::Scalar colour = candidate.kind == planner::CandidateKind::Ugv          ? red
                              : candidate.kind == planner::CandidateKind::PassiveMav ? green
                                                                                     : blue;
    const Eigen::Vector2d tip =
        candidate.position +
        arrow * Eigen::Vector2d(std::cos(candidate.yaw), std::sin(candidate.yaw));
    cv::arrowedLine(image, toPixel(candidate.position), toPixel(tip), colour, 2, cv::LINE_AA, 0,
                    0.3);
  }
  return encodePicturePng(image);
}

int runMap(const MapOptions& options) {
  if (options.noise != "on" && options.noise != "off")
    throw InputError("--noise: must be on or off (" + options.noise + ")");
  const world::RayCasterBackend backend = rayCasterBackend(options.raycaster);
  if (options.scan_from.empty()) throw InputError("--scan-from: give at least one");
  const std::filesystem::path out(options.out);
  checkOutputDirectory(out);
  LoadedScene loaded = loadScene(options.scene_file);
  const world::Scene& scene = loaded.scene;
  std::vector<ScanFrom> scans;
  for (const std::string& text : options.scan_from)
    scans.push_back(parseScanFrom(text, loaded, options.scene_file));
  if (options.noise == "off") loaded.sensors.disableNoise();
  const std::uint64_t seed = options.seed ? *options.seed : scene.seed;

  // Robots at their starts, moved to each scan pose in turn.
  std::vector<Eigen::Isometry3d> body_poses;
  for (const world::RobotSpec& robot : scene.robots) body_poses.push_back(startBodyPose(robot));
  const auto caster = world::makeRayCaster(backend, scene);
  planner::TeamMap map(scene, mappingParams(loaded),
                       world::Rng::stream(seed, "team", "pose_noise"));
  std::map<std::string, world::Rng> streams;
  auto stream = [&](const std::string& robot, const std::string& sensor) -> world::Rng& {
    const std::string key = robot + "/" + sensor;
    auto found = streams.find(key);
    if (found == streams.end())
      found = streams.emplace(key, world::Rng::stream(seed, robot, sensor)).first;
    return found->second;
  };
  std::vector<char> scanned(scene.robots.size(), 0);
  for (const ScanFrom& scan : scans) {
    const int own = static_cast<int>(scan.robot - scene.robots.data());
    body_poses[static_cast<std::size_t>(own)] = scan.X_WB;
    scanned[static_cast<std::size_t>(own)] = 1;
    std::vector<world::RobotBody> bodies;
    for (std::size_t i = 0; i < scene.robots.size(); ++i)
      bodies.push_back(robotBody(scene.robots[i], body_poses[i]));
    caster->setRobotBodies(bodies);
    const sensors::SensorSet& set = loaded.sensors.forRobot(scan.robot->name);
    if (scan.robot->type == world::RobotType::Ugv) {
      world::Rng& rng = stream(scan.robot->name, "lrf");
      const sensors::Lrf lrf(set.lrf, rng);
      const Eigen::Isometry3d X_WS = sensors::lrfPose(scan.X_WB, set.lrf);
      map.addScan(lrf.measure(*caster, X_WS, own, rng), X_WS);
    } else {
      world::Rng& sonar_rng = stream(scan.robot->name, "sonar");
      const sensors::Sonar sonar(set.sonar, sonar_rng);
      map.addSonar(sonar.measure(*caster, sensors::sonarPose(scan.X_WB), own, sonar_rng), set.sonar,
                   scan.X_WB.translation().head<2>());
      world::Rng& depth_rng = stream(scan.robot->name, "depth");
      const sensors::DepthSensor depth(set.depth);
      const Eigen::Isometry3d X_WC = sensors::depthOpticalPose(scan.X_WB);
      map.addActiveDepth(depth.measure(*caster, X_WC, own, depth_rng), X_WC);
    }
  }

  std::vector<Eigen::Vector2d> ugvs, mavs;
  std::vector<PictureRobot> pictured;
  for (std::size_t i = 0; i < scene.robots.size(); ++i) {
    const Eigen::Vector2d position = body_poses[i].translation().head<2>();
    const bool mav = scene.robots[i].type == world::RobotType::Mav;
    (mav ? mavs : ugvs).push_back(position);
    const Eigen::Vector3d heading = body_poses[i].linear().col(0);
    pictured.push_back(
        PictureRobot{position, std::atan2(heading.y(), heading.x()), mav, mav && scanned[i]});
  }
  const planner::FrontierSet frontiers = map.frontiers(ugvs, mavs);
  const world::GroundTruth truth = planner::TeamMap::truthFor(
      scene, map.grid(), sensors::groundTruthParams(loaded.sensors, map.grid().resolution()));
  const planner::MapQuality quality = map.quality(truth, world::sceneSolids(scene));

  std::filesystem::create_directories(out);
  map.grid().writeMapServer(out / "map");
  map.aerial().writePcd(out / "aerial.pcd");
  world::writeFileAtomically(out / "frontiers.json", frontiersJson(frontiers).dump(2) + "\n");
  world::writeFileAtomically(out / "map.png", mapPicturePng(map, frontiers, pictured));
  std::cout << fmt::format(
      "{} scans; frontiers: {} UGV, {} passive MAV, {} MAV ({} unreachable left out); coverage F "
      "{:.1f} %, A {:.1f} %; map error {:.2f} %, aerial RMS {:.3f} m over {} points; wrote {}\n",
      scans.size(), frontiers.ugv.size(), frontiers.passive_mav.size(), frontiers.mav.size(),
      frontiers.unreachable, 100.0 * quality.coverage_F, 100.0 * quality.coverage_A,
      100.0 * quality.map_error_F, quality.aerial_rms_m, quality.cloud_points, out.string());
  return kExitOk;
}

void registerMap(CLI::App& app, Commands& commands) {
  auto options = std::make_shared<MapOptions>();
  CLI::App* map = app.add_subcommand(
      "map", "Build the maps and frontiers from every sensor of robots at given poses");
  map->add_option("scene", options->scene_file, "Scene file (YAML)")->required();
  map->add_option("--scan-from", options->scan_from,
                  "ROBOT@x,y,yaw_deg[,z]: take ROBOT's sensors there (repeatable, in order; a MAV "
                  "is active)")
      ->required()
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  map->add_option("--out", options->out,
                  "Output directory: map.pgm, map.yaml, aerial.pcd, frontiers.json, map.png")
      ->required();
  map->add_option("--noise", options->noise, "on or off")->capture_default_str();
  map->add_option("--raycaster", options->raycaster,
                  "Ray-casting backend: bullet or embree (default: embree where built)");
  map->add_option("--seed", options->seed, "Master seed (default: the scene's)");
  commands.push_back({map, [options] { return runMap(*options); }});
}

}  // namespace ugvmav::tools
