#include "tools/cli/fuse_desks_command.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "planner/desk_fusion.hpp"
#include "tools/cli/cli_common.hpp"
#include "world/atomic_file.hpp"
#include "world/numeric.hpp"

namespace ugvmav::tools {
namespace {

// What a desk is judged by: its visit, the placed segments fused together (nullptr: none was
// placed).
const planner::SegmentResult* visitOf(const planner::DeskFlight& flight) {
  return flight.visit.placed ? &flight.visit : nullptr;
}

}  // namespace

int runFuseDesks(const FuseDesksOptions& options) {
  const LoadedScene loaded = loadScene(options.scene_file, options.set_options);
  if (!(options.height >= 1.0 && options.height <= 3.0))
    throw InputError(fmt::format("--height: must be in [1, 3] m ({:g})", options.height));
  for (int index : options.desks)
    if (index < 0 || index >= static_cast<int>(loaded.scene.objects.size()) ||
        loaded.scene.objects[static_cast<std::size_t>(index)].type != world::ObjectType::Desk)
      throw InputError(
          fmt::format("--desk: object {} of {} is not a desk", index, options.scene_file));
  // The first UGV's tracker and LRF, the first MAV's down camera (every robot has its own
  // set-up; this flies one pair's).
  const world::RobotSpec *ugv = nullptr, *mav = nullptr;
  for (const world::RobotSpec& robot : loaded.scene.robots) {
    if (robot.type == world::RobotType::Ugv && ugv == nullptr) ugv = &robot;
    if (robot.type == world::RobotType::Mav && mav == nullptr) mav = &robot;
  }
  const sensors::SensorSet& ugv_set =
      ugv != nullptr ? loaded.sensors.forRobot(ugv->name) : loaded.sensors.defaults;
  const sensors::SensorSet& mav_set =
      mav != nullptr ? loaded.sensors.forRobot(mav->name) : loaded.sensors.defaults;
  planner::DeskFlightParams flight;
  flight.height = options.height;
  flight.seed = options.seed;
  flight.grid_resolution = loaded.planner.mapping.occupancy.resolution;
  flight.scan_height = ugv_set.lrf.mount_height;
  const planner::CameraMappingParams mapping;
  const std::vector<planner::DeskFlight> flights =
      planner::flyOverDesks(loaded.scene, ugv_set.marker, mav_set.camera_down, loaded.fleet.drift,
                            flight, mapping, options.desks);

  constexpr double kDegree = world::kRadiansPerDegree;
  std::cout << fmt::format(
      "{}: {} desks, MAV at {:g} m, seed {}\n\n"
      "| desk | size, m | UGV at | frames (fixes) | estimate error, m | segments | keyframes | "
      "points (elevated, over the region) | Eq. 15 scale error | placed | region coverage | PCA "
      "θ, s | PCA | PCA + ICP | ICP alone | vertical RMS placed / PCA / PCA + ICP, m | note |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
      options.scene_file, flights.size(), options.height, options.seed);
  nlohmann::json out = nlohmann::json::array();
  std::vector<double> scale_errors, placed_rotation, placed_translation, pca_rotation,
      pca_translation, icp_rotation, icp_translation, alone_rotation, alone_translation;
  int accepted = 0;
  // "rotation° / translation m" of a placement.
  auto pose = [](double rotation_deg, double translation) {
    return fmt::format("{:.2f}° / {:.3f} m", rotation_deg, translation);
  };
  for (const planner::DeskFlight& f : flights) {
    const planner::SegmentResult* s = visitOf(f);
    const std::string desk = fmt::format("{}{}", f.object_index, f.desk.legs ? " (legs)" : "");
    const std::string size =
        fmt::format("{:.2f} × {:.2f} × {:.2f}", f.desk.size.x(), f.desk.size.y(), f.desk.height);
    nlohmann::json row = {{"object", f.object_index},
                          {"legs", f.desk.legs},
                          {"center", {f.desk.center.x(), f.desk.center.y()}},
                          {"skipped", f.skipped},
                          {"ugv", {f.ugv.x(), f.ugv.y()}},
                          {"frames", f.frames},
                          {"fixes", f.fixes},
                          {"estimate_error_m", f.estimate_error},
                          {"segments", f.segments.size()}};
    nlohmann::json segments = nlohmann::json::array();
    for (const planner::SegmentResult& segment : f.segments)
      segments.push_back(
          {{"first_frame", segment.first_frame},
           {"last_frame", segment.last_frame},
           {"keyframes", segment.keyframes},
           {"ended", segment.ended},
           {"placed", segment.placed},
           {"scale_pairs", segment.scale.pairs - segment.scale.rejected},
           {"scale_error",
            segment.true_scale > 0.0 ? segment.scale.scale / segment.true_scale - 1.0 : 0.0},
           {"placement_residual_m", segment.placement_residual},
           {"rotation_error_deg", segment.rotation_error_deg},
           {"translation_error_m", segment.translation_error}});
    row["segment_results"] = segments;
    if (!f.skipped.empty() || s == nullptr) {
      std::cout << fmt::format(
          "| {} | {} | — | {} | — | {} | | | | | | | | | | | {} |\n", desk, size, f.frames,
          f.segments.size(),
          f.skipped.empty() ? "no segment was placed (tracking, or Eq. 15)" : f.skipped);
      out.push_back(row);
      continue;
    }
    const double scale_error = s->true_scale > 0.0 ? s->scale.scale / s->true_scale - 1.0 : 0.0;
    if (s->true_scale > 0.0) {
      scale_errors.push_back(std::abs(scale_error));
      placed_rotation.push_back(s->rotation_error_deg);
      placed_translation.push_back(s->translation_error);
    }
    const bool region = s->region_points > 0;
    if (region) {
      alone_rotation.push_back(s->icp_alone_rotation_error_deg);
      alone_translation.push_back(s->icp_alone_translation_error);
    }
    accepted += s->fused;
    if (s->pca_measured) {
      pca_rotation.push_back(s->pca_rotation_error_deg);
      pca_translation.push_back(s->pca_translation_error);
      icp_rotation.push_back(s->icp_rotation_error_deg);
      icp_translation.push_back(s->icp_translation_error);
    }
    const std::string note =
        s->fused              ? (s->icp_converged ? "fused" : "fused (ICP did not converge)")
        : s->pca_refused      ? "PCA refused: " + s->refusal
        : s->region_cells > 0 ? "region too large or small, or too few points over it"
                              : "no unknown region (the LRF sees under a table on legs)";
    auto measured = [&](double rotation_deg, double translation) {
      return s->pca_measured ? pose(rotation_deg, translation) : std::string("—");
    };
    std::cout << fmt::format(
        "| {} | {} | ({:.2f}, {:.2f}) | {} ({}) | {:.3f} | {} | {} | {} ({}, {}) | {:+.1f} % | {} "
        "| {} | {} | {} | {} | {} | {:.3f} / {} / {} | {} |\n",
        desk, size, f.ugv.x(), f.ugv.y(), f.frames, f.fixes, f.estimate_error, f.segments.size(),
        s->keyframes, s->points, s->elevated_points, s->region_points, 100.0 * scale_error,
        pose(s->rotation_error_deg, s->translation_error),
        region ? fmt::format("{:.0f} %", 100.0 * s->region_coverage) : "—",
        s->pca_measured ? fmt::format("{:.1f}°, {:.3f}", s->pca.rotation / kDegree, s->pca.scale)
                        : "—",
        measured(s->pca_rotation_error_deg, s->pca_translation_error),
        measured(s->icp_rotation_error_deg, s->icp_translation_error),
        region ? pose(s->icp_alone_rotation_error_deg, s->icp_alone_translation_error) : "—",
        s->rms_placed, s->pca_measured ? fmt::format("{:.3f}", s->rms_pca) : "—",
        s->pca_measured ? fmt::format("{:.3f}", s->rms_icp) : "—", note);
    row.update({{"keyframes", s->keyframes},
                {"points", s->points},
                {"elevated_points", s->elevated_points},
                {"region_points", s->region_points},
                {"region_coverage", s->region_coverage},
                {"ended", s->ended},
                {"scale", s->scale.scale},
                {"true_scale", s->true_scale},
                {"scale_error", scale_error},
                {"rotation_error_deg", s->rotation_error_deg},
                {"translation_error_m", s->translation_error},
                {"region_cells", s->region_cells},
                {"fused", s->fused},
                {"pca_measured", s->pca_measured},
                {"pca_refused", s->pca_refused},
                {"refusal", s->refusal},
                {"pca_rotation_deg", s->pca.rotation / kDegree},
                {"pca_scale", s->pca.scale},
                {"pca_rotation_error_deg", s->pca_rotation_error_deg},
                {"pca_translation_error_m", s->pca_translation_error},
                {"icp_converged", s->icp_converged},
                {"icp_rotation_error_deg", s->icp_rotation_error_deg},
                {"icp_translation_error_m", s->icp_translation_error},
                {"icp_alone_converged", s->icp_alone_converged},
                {"icp_alone_rotation_error_deg", s->icp_alone_rotation_error_deg},
                {"icp_alone_translation_error_m", s->icp_alone_translation_error},
                {"rms_placed_m", s->rms_placed},
                {"rms_pca_m", s->rms_pca},
                {"rms_icp_m", s->rms_icp}});
    out.push_back(row);
  }
  std::cout << fmt::format(
      "\nmedians: |Eq. 15 scale error| {:.1f} % and placed {} over {} desks; over a region on {}: "
      "ICP alone {}, PCA {}, PCA + ICP {}; PCA accepted on {}\n",
      100.0 * world::median(scale_errors),
      pose(world::median(placed_rotation), world::median(placed_translation)), scale_errors.size(),
      alone_rotation.size(), pose(world::median(alone_rotation), world::median(alone_translation)),
      pose(world::median(pca_rotation), world::median(pca_translation)),
      pose(world::median(icp_rotation), world::median(icp_translation)), accepted);
  if (!options.json.empty()) world::writeFileAtomically(options.json, out.dump(2) + "\n");
  return kExitOk;
}

void registerFuseDesks(CLI::App& app, Commands& commands) {
  auto options = std::make_shared<FuseDesksOptions>();
  CLI::App* command = app.add_subcommand(
      "fuse-desks",
      "The paper's Section V per desk: a MAV flies over each desk with its down camera while a "
      "UGV tracks its marker; monocular mapping, Eq. 15 scale, PCA/ICP fusion, errors against "
      "the truth");
  command->add_option("scene", options->scene_file, "Scene file (YAML)")->required();
  command->add_option("--desk", options->desks,
                      "Fly over this object of the scene's list only, from 0 (repeatable)");
  command->add_option("--seed", options->seed, "Seed of the marker, drift and camera noise")
      ->capture_default_str();
  command->add_option("--height", options->height, "The MAV's height over the floor, m")
      ->capture_default_str();
  command->add_option("--json", options->json, "Write the per-desk results to this JSON file");
  command->add_option("--set", options->set_options,
                      "Override a scene key, KEY=VALUE (repeatable; e.g. "
                      "sensors.camera_down.noise.pixel_stddev=4)");
  commands.push_back({command, [options] { return runFuseDesks(*options); }});
}

}  // namespace ugvmav::tools
