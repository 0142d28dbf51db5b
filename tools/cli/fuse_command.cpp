#include "tools/cli/fuse_command.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "planner/camera_mapping.hpp"
#include "sensors/frames.hpp"
#include "sensors/mounts.hpp"
#include "tools/cli/cli_common.hpp"
#include "world/atomic_file.hpp"
#include "world/image_io.hpp"
#include "world/map_image.hpp"
#include "world/numeric.hpp"
#include "world/ray_caster.hpp"

namespace ugvmav::tools {
namespace {

namespace fs = std::filesystem;

nlohmann::json readJson(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot be read");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& error) {
    throw InputError(file.string() + ": not JSON (" + error.what() + ")");
  }
}

// The robot's estimated body positions by time from trajectories.csv (t, estimated x, y, z).
std::vector<std::pair<double, Eigen::Vector3d>> estimates(const fs::path& file,
                                                          const std::string& robot) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot be read");
  auto fieldsOf = [](const std::string& line) {
    std::vector<std::string> fields;
    std::stringstream s(line);
    for (std::string field; std::getline(s, field, ',');) fields.push_back(field);
    return fields;
  };
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = fieldsOf(line);
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      throw InputError(fmt::format("{}:1: no column '{}'", file.string(), name));
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t t = column("t"), agent = column("agent"), ex = column("estimated_x"),
                    ey = column("estimated_y"), ez = column("estimated_z");
  std::vector<std::pair<double, Eigen::Vector3d>> out;
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    const std::vector<std::string> fields = fieldsOf(line);
    if (fields.size() <= std::max({t, agent, ex, ey, ez}) || fields[agent] != robot) continue;
    try {
      out.emplace_back(
          std::stod(fields[t]),
          Eigen::Vector3d(std::stod(fields[ex]), std::stod(fields[ey]), std::stod(fields[ez])));
    } catch (const std::exception&) {
      throw InputError(fmt::format("{}:{}: not a number in the estimate", file.string(), number));
    }
  }
  return out;
}

}  // namespace

int runFuse(const FuseOptions& options) {
  const fs::path run(options.run_dir);
  if (!fs::is_directory(run)) throw InputError("RUN_DIR: not a folder (" + options.run_dir + ")");
  const fs::path camera = run / "camera";
  if (!fs::is_directory(camera))
    throw InputError(fmt::format("{}: no camera/ (record the run with --record-camera MAV:down)",
                                 options.run_dir));
  std::vector<fs::path> infos;
  for (const auto& entry : fs::directory_iterator(camera)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("camera_info_", 0) == 0 && entry.path().extension() == ".json")
      infos.push_back(entry.path());
  }
  std::sort(infos.begin(), infos.end());
  if (infos.size() < 2) throw InputError(camera.string() + ": fewer than 2 camera frames");
  const nlohmann::json first = readJson(infos.front());
  const std::string robot = first.value("robot", "");
  if (first.value("camera", "") != "down")
    throw InputError(fmt::format("{}: the {} camera; fuse maps from a MAV's down camera",
                                 infos.front().string(), first.value("camera", "?")));
  world::CameraIntrinsics intrinsics;
  intrinsics.width = first.at("width");
  intrinsics.height = first.at("height");
  intrinsics.fx = first.at("fx");
  intrinsics.fy = first.at("fy");
  intrinsics.cx = first.at("cx");
  intrinsics.cy = first.at("cy");

  // The scene (the truth's surfaces), the MAV's estimates, the run's grid.
  const nlohmann::json summary = readJson(run / "summary.json");
  const std::string scene_file =
      !options.scene_file.empty() ? options.scene_file : summary.value("scene_file", "");
  const LoadedScene loaded = loadScene(scene_file);
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), loaded.scene);
  const auto track = estimates(run / "trajectories.csv", robot);
  if (track.empty())
    throw InputError(
        fmt::format("{}: no rows of '{}'", (run / "trajectories.csv").string(), robot));
  planner::GridCells grid;
  try {
    const world::MapImage image = world::loadMapImage(run / "map.yaml", "map.yaml", 100000000ull);
    grid.width = image.width;
    grid.height = image.height;
    grid.resolution = image.resolution;
    grid.origin = image.origin;
    for (const world::MapCell cell : image.cells)
      grid.state.push_back(cell == world::MapCell::Unknown ? -1
                           : cell == world::MapCell::Free  ? 0
                                                           : 1);
  } catch (const world::MapImageError& error) {
    throw InputError(std::string(error.what()));
  }

  std::vector<planner::CameraFrame> frames;
  std::vector<fs::path> images;  // frames[i]'s rgb_NNNN.png
  for (const fs::path& info_file : infos) {
    const nlohmann::json info = readJson(info_file);
    planner::CameraFrame frame;
    frame.index = info.value("frame", 0);
    frame.stamp = info.value("stamp_s", 0.0);
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) T(r, c) = info.at("T_W_C").at(r).at(c);
    Eigen::Isometry3d X_WC(T);
    frame.truth = X_WC;
    frame.gravity = X_WC.rotation().transpose() * -Eigen::Vector3d::UnitZ();  // the IMU's
    // The estimate at the frame's stamp (the nearest row, the earlier of two as near; the rows
    // are in time order), its down camera at the marker centre.
    auto after = std::lower_bound(track.begin(), track.end(), frame.stamp,
                                  [](const auto& row, double t) { return row.first < t; });
    if (after == track.end() || (after != track.begin() && frame.stamp - std::prev(after)->first <=
                                                               after->first - frame.stamp))
      after = std::prev(after);
    const Eigen::Vector3d body = after->second;
    frame.estimated_position =
        sensors::markerCenter(sensors::planarPose(body.x(), body.y(), body.z(), 0.0));
    std::string rgb_name = info_file.filename().string();
    rgb_name.replace(0, std::string("camera_info_").size(), "rgb_");
    rgb_name.replace(rgb_name.size() - 5, 5, ".png");
    images.push_back(camera / rgb_name);
    frames.push_back(std::move(frame));
  }
  // A frame's image, read when the mapper needs it.
  auto image_of = [&](std::size_t i) {
    const fs::path& file = images[i];
    std::vector<unsigned char> bytes;
    if (!world::readImageFile(file, bytes)) throw InputError(file.string() + ": cannot be read");
    world::DecodedImage decoded;
    try {
      decoded = world::decodeImage(bytes);
    } catch (const world::ImageError& error) {
      throw InputError(file.string() + ": " + error.what());
    }
    if (decoded.width != intrinsics.width || decoded.height != intrinsics.height ||
        decoded.channels < 3)
      throw InputError(file.string() + ": not a colour image of the camera's size");
    world::RenderedFrame image;
    image.width = decoded.width;
    image.height = decoded.height;
    image.rgb.resize(static_cast<std::size_t>(decoded.width) * decoded.height * 3);
    for (int row = 0; row < decoded.height; ++row)
      for (int column = 0; column < decoded.width; ++column)
        for (int channel = 0; channel < 3; ++channel)
          image.rgb[(static_cast<std::size_t>(row) * decoded.width + column) * 3 + channel] =
              static_cast<std::uint8_t>(decoded.at(column, row, channel) * 255 / decoded.max_value);
    return image;
  };
  const auto surface = planner::trueSurfaceHeight(*caster);
  const std::vector<planner::SegmentResult> results =
      planner::mapFromCamera(frames, image_of, intrinsics, &grid, surface);

  std::cout << fmt::format(
      "{}: {} frames of {}'s down camera, {} segments\n\n| segment (frames) | keyframes | points "
      "(elevated) | Eq. 15 scale | true scale | scale error | rotation error, ° | translation "
      "error, m | region cells | PCA θ, ° | PCA s | RMS placed, m | after PCA | after ICP | ended "
      "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
      options.run_dir, frames.size(), robot, results.size());
  nlohmann::json out = nlohmann::json::array();
  for (const planner::SegmentResult& r : results) {
    const double error = r.true_scale > 0.0 ? r.scale.scale / r.true_scale - 1.0 : 0.0;
    std::cout << fmt::format(
        "| {}–{} | {} | {} ({}) | {:.4f} | {:.4f} | {:+.1f} % | {:.2f} | {:.3f} | {} | {} | {} | "
        "{:.3f} | {} | {} | {} |\n",
        r.first_frame, r.last_frame, r.keyframes, r.points, r.elevated_points, r.scale.scale,
        r.true_scale, 100.0 * error, r.rotation_error_deg, r.translation_error, r.region_cells,
        r.pca_measured ? fmt::format("{:.1f}", r.pca.rotation / world::kRadiansPerDegree) : "—",
        r.pca_measured ? fmt::format("{:.3f}{}", r.pca.scale,
                                     r.pca_refused ? " (refused: " + r.refusal + ")" : "")
                       : "—",
        r.rms_placed, r.pca_measured ? fmt::format("{:.3f}", r.rms_pca) : "—",
        r.pca_measured ? fmt::format("{:.3f}", r.rms_icp) : "—", r.ended);
    out.push_back({{"first_frame", r.first_frame},
                   {"last_frame", r.last_frame},
                   {"keyframes", r.keyframes},
                   {"points", r.points},
                   {"elevated_points", r.elevated_points},
                   {"scale", r.scale.scale},
                   {"scale_pairs", r.scale.pairs},
                   {"scale_rejected", r.scale.rejected},
                   {"true_scale", r.true_scale},
                   {"scale_error", error},
                   {"rotation_error_deg", r.rotation_error_deg},
                   {"translation_error_m", r.translation_error},
                   {"fused", r.fused},
                   {"pca_refused", r.pca_refused},
                   {"refusal", r.refusal},
                   {"region_coverage", r.region_coverage},
                   {"region_points", r.region_points},
                   {"pca_rotation_error_deg", r.pca_rotation_error_deg},
                   {"pca_translation_error_m", r.pca_translation_error},
                   {"icp_rotation_error_deg", r.icp_rotation_error_deg},
                   {"icp_translation_error_m", r.icp_translation_error},
                   {"region_cells", r.region_cells},
                   {"pca_rotation_deg", r.pca.rotation / world::kRadiansPerDegree},
                   {"pca_scale", r.pca.scale},
                   {"icp_converged", r.icp_converged},
                   {"rms_placed_m", r.rms_placed},
                   {"rms_pca_m", r.rms_pca},
                   {"rms_icp_m", r.rms_icp},
                   {"ended", r.ended}});
  }
  if (!options.json.empty()) world::writeFileAtomically(options.json, out.dump(2) + "\n");
  return kExitOk;
}

void registerFuse(CLI::App& app, Commands& commands) {
  auto options = std::make_shared<FuseOptions>();
  CLI::App* fuse = app.add_subcommand(
      "fuse",
      "Camera-based aerial mapping of a run recorded with --record-camera MAV:down: monocular "
      "segments, Eq. 15 scale, PCA/ICP fusion onto the grid, errors against the truth");
  fuse->add_option("run_dir", options->run_dir, "The run's output folder")->required();
  fuse->add_option("--scene", options->scene_file,
                   "The run's scene file (default: summary.json's scene_file)");
  fuse->add_option("--json", options->json, "Write the per-segment results to this JSON file");
  commands.push_back({fuse, [options] { return runFuse(*options); }});
}

}  // namespace ugvmav::tools
