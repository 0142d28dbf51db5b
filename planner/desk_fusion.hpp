// The paper's Section V per desk (issue 23; `ugvmav fuse-desks`): for each desk of a scene, a
// scripted flight of a MAV over it — a lawnmower at a fixed height with its down camera — while a
// UGV parked beside the desk tracks the MAV's marker (the geometric tracker with its noise) and
// the MAV's own estimate drifts between the fixes (robots::MavPoseEstimate, as in a run). The
// rendered frames go through mapFromCamera: monocular mapping, Eq. 15's scale, the Eq. 13
// placement, and the PCA and ICP fusion onto the grid the UGVs' LRF maps of the scene (each
// solid's outline occupied, its inside unknown). Every step's error is taken against the truth.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "planner/camera_mapping.hpp"
#include "robots/pose_estimate.hpp"
#include "sensors/camera_params.hpp"
#include "sensors/marker_tracker.hpp"
#include "world/scene.hpp"

namespace ugvmav::planner {

/// The flight over one desk and where its UGV waits.
struct DeskFlightParams {
  double height = 1.5;         ///< MAV body centre above the floor, m
  double margin = 0.3;         ///< the lawnmower's reach beyond the desk's edges, m
  double line_spacing = 0.35;  ///< between the lawnmower's lines, m
  double speed = 0.3;          ///< along the path, m/s (the frames at the down camera's rate)
  double lead_in = 0.6;        ///< m flown along the first line before it reaches the desk
  /// The UGV's spot: this far out from the desk's edge (m), beside the middle of one of its four
  /// sides, the one from which its tracker sees the MAV in the most frames.
  std::vector<double> ugv_standoffs = {0.6, 0.9};
  double grid_resolution = 0.05;  ///< the LRF grid's cells, m
  double scan_height = 0.30;  ///< the LRF's plane above the floor, m: solids across it are mapped
  std::uint64_t seed = 1;     ///< the marker noise, the drift and the camera noise
  void validate() const;      ///< throws std::invalid_argument naming the field
};

/// What one desk's flight gave.
struct DeskFlight {
  int object_index = -1;  ///< in Scene::objects
  world::SceneObject desk;
  std::string skipped;                            ///< why it was not flown (empty: flown)
  Eigen::Vector2d ugv = Eigen::Vector2d::Zero();  ///< the UGV's spot, m
  int frames = 0, fixes = 0;                      ///< frames rendered, marker fixes of the estimate
  double estimate_error = 0.0;  ///< m: mean |estimated - true| camera position over the frames
  std::vector<SegmentResult> segments;  ///< mapFromCamera's (one, unless tracking was lost)
  SegmentResult visit;                  ///< the placed segments fused together (fuseVisit)
};

/// The grid that a UGV's LRF at `scan_height` (m) makes of the scene's static geometry, at
/// `resolution` m over the scene's bounds: a cell whose centre lies in a solid that crosses the
/// scan plane is occupied when one of its 4 neighbours lies outside it (the faces the LRF sees)
/// and unknown otherwise (a solid's inside); every other cell free. A table on legs leaves only
/// its legs.
GridCells lrfGrid(const world::Scene& scene, double resolution, double scan_height);

/// Flies over the desks `desks` (indices into scene.objects, each a desk; empty: every desk) in
/// order: `marker` is the UGV's tracker, `down` the MAV's down camera (its rate, intrinsics and
/// noise), `drift` the MAV's estimate. Renders through EGL (throws world::RenderError without
/// it); std::invalid_argument for an index that is not a desk.
std::vector<DeskFlight> flyOverDesks(const world::Scene& scene, const sensors::MarkerParams& marker,
                                     const sensors::CameraParams& down,
                                     const robots::DriftParams& drift,
                                     const DeskFlightParams& flight,
                                     const CameraMappingParams& mapping,
                                     const std::vector<int>& desks = {});

}  // namespace ugvmav::planner
