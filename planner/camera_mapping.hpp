// Camera-based aerial mapping of a recorded run (the paper's Section V, issue 23; `ugvmav fuse`):
// a MAV's camera frames split into segments (visits), each mapped by the monocular mapper, put
// into the world by Eq. 15's scale and the MAV's estimated (marker-fixed) positions at its
// keyframes (Eq. 13), then fused onto the grid's nearest unknown region by PCA and ICP. With the
// frames' true poses and the scene's true surfaces it reports each step's errors.
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <optional>
#include <vector>

#include "planner/map_fusion.hpp"
#include "planner/monocular_mapping.hpp"
#include "world/camera_intrinsics.hpp"
#include "world/renderer.hpp"

namespace ugvmav::world {
class RayCaster;
}

namespace ugvmav::planner {

/// One recorded frame of a MAV's camera, all but its image (mapFromCamera asks for that).
struct CameraFrame {
  int index = 0;       ///< frame number in the recording
  double stamp = 0.0;  ///< s
  /// The camera's world position from the MAV's own estimate (marker fixes and drift), m.
  Eigen::Vector3d estimated_position = Eigen::Vector3d::Zero();
  /// Gravity in the optical frame (the MAV's IMU: roll and pitch).
  std::optional<Eigen::Vector3d> gravity;
  /// The true optical pose, for the errors (not used by the mapping).
  std::optional<Eigen::Isometry3d> truth;
};

/// Settings of the camera-based mapping.
struct CameraMappingParams {
  MonocularParams monocular;
  double flying_height =
      0.5;  ///< m: frames with the camera lower (landed, taking off) are left out
  double elevated_above = 0.3;  ///< m: cloud points above this height are the elevated region's
  double region_reach =
      1.0;  ///< m: the unknown region is looked for this far from the cloud's mean
  double region_max_area = 8.0;  ///< m²: a larger unknown region is not a desk's (left unfused)
  /// The region includes its occupied outline (a solid desk's faces as the LRF mapped them):
  /// the unknown inside alone is a cell short of the top on every side.
  bool region_outline = true;
  /// The cloud's points fused are those within this of a region cell, m (the rest are its
  /// neighbours': a footprint that reaches past the desk's edges sees them).
  double region_gate = 0.15;
  int min_keyframes = 4;         ///< a segment with fewer is not reported
  double scale_baseline = 0.1;   ///< m: Eq. 15's pairs are at least this far apart
  int min_observations = 4;      ///< the cloud keeps points seen in at least this many frames
  /// PCA's correction is refused beyond these (the cloud is already scaled and placed by Eq.
  /// 13-15; a larger change means the region is not the cloud's): |s - 1| and |θ|.
  double pca_max_scale_change = 0.25;
  double pca_max_turn_deg = 20.0;
  /// PCA compares the cloud's shape with the region's: its correction is refused unless this
  /// share of the region's cells holds a point of the cloud.
  double pca_min_coverage = 0.7;
  /// In a run (planner.aerial_source: camera): a cell of a keyframe's view takes the height of
  /// the nearest cloud point within this, m; a cell with none is not seen.
  double surface_fill_radius = 0.3;
  /// In a run (and for a visit's pooled segments, fuseVisit): a segment's points are placed once
  /// Eq. 15 has this many pairs left after its outlier rejection; points below the floor by more
  /// than floor_tolerance (m) or less than min_point_depth (m) below the camera are not given to
  /// the map.
  int min_scale_pairs = 3;
  /// In a run: nor while the placed keyframes lie further than this (RMS, m) from the estimate's
  /// positions (fuseVisit does not use it: over a desk it left out segments placed within 4 cm).
  double max_placement_residual = 0.05;
  /// In a run: a point is given once at least min_neighbours of the segment's points lie in the
  /// cubes of side neighbour_radius (m) round it (a statistical outlier test of the cloud).
  int min_neighbours = 3;
  double neighbour_radius = 0.1;
  double floor_tolerance = 0.1;
  double min_point_depth = 0.3;
};

/// What one segment gave.
struct SegmentResult {
  int first_frame = 0, last_frame = 0;  ///< recording frame numbers
  int frames = 0, keyframes = 0;
  /// Cloud points kept (seen in min_observations frames or more), and those above
  /// elevated_above.
  int points = 0, elevated_points = 0;
  std::string ended;                    ///< why the segment ended ("lost: ...", "landed", "end")
  ScaleEstimate scale;                  ///< Eq. 15
  double true_scale = 0.0;          ///< the visual trajectory's similarity to the truth (0: none)
  double rotation_error_deg = 0.0;  ///< placement (Eq. 13) against the truth
  double translation_error = 0.0;   ///< m: mean over the keyframes of placed - true centre
  bool fused = false;               ///< a region was found and PCA's correction applied
  bool pca_measured = false;        ///< PCA and PCA + ICP ran (their errors are set)
  bool pca_refused = false;         ///< PCA ran but its correction was not applied: `refusal`
  std::string refusal;              ///< why PCA's correction was refused
  double region_coverage = 0.0;     ///< share of the region's cells holding a point (0..1)
  int region_cells = 0;
  int region_points = 0;  ///< elevated points over the region (those fused)
  PlanarAlignment pca;
  bool icp_converged = false;
  /// Elevated points' vertical RMS to the true surface under them (m): as placed, after PCA,
  /// after PCA and ICP (0 without a surface function); once a region is found, over the points
  /// over it.
  double rms_placed = 0.0, rms_pca = 0.0, rms_icp = 0.0;
  /// When PCA ran (pca_measured): the placement after PCA, and after PCA and ICP, against the
  /// truth (as rotation_error_deg and translation_error), whether or not it was applied.
  double pca_rotation_error_deg = 0.0, pca_translation_error = 0.0;
  double icp_rotation_error_deg = 0.0, icp_translation_error = 0.0;
  /// Once a region is found: ICP alone from the placement (no PCA), against the truth.
  bool icp_alone_converged = false;
  double icp_alone_rotation_error_deg = 0.0, icp_alone_translation_error = 0.0;
  std::vector<Eigen::Vector3d> cloud;  ///< the placed cloud (after PCA and ICP when fused), m
  /// Placed by Eq. 13 (Eq. 15 found a scale): the kept points as placed (world, m), the
  /// placement's rotation, and with the truth the keyframes' placed and true centres (m) and the
  /// rotation of the visual trajectory's true similarity (the errors above are taken from them).
  bool placed = false;
  double placement_residual = 0.0;  ///< m: placementResidual of the placement
  std::vector<Eigen::Vector3d> placed_cloud;
  Eigen::Matrix3d placed_rotation = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d true_rotation = Eigen::Matrix3d::Identity();
  std::vector<Eigen::Vector3d> placed_keyframes, true_keyframes;
};

/// One visit of a region fused as a whole: the placed segments of `segments` (a visit whose
/// tracking was lost is several) with min_scale_pairs pairs left to Eq. 15 pooled, their clouds as
/// placed by Eq. 13 taken together onto the grid's region as one segment's is (region, gate,
/// coverage, PCA, ICP; the errors over all their keyframes). Frames, keyframes and points are the
/// pooled segments' sums; the scale and its error, first/last frame and `ended` are those of the
/// segment with the most keyframes; rotation errors are the keyframe-weighted mean over the
/// segments. Without a placed segment, the result has `placed` false.
SegmentResult fuseVisit(const std::vector<SegmentResult>& segments, const GridCells* grid,
                        const std::function<double(const Eigen::Vector2d&)>& surface_height,
                        const CameraMappingParams& params);

/// Eq. 13's placement of a segment: its map frame levelled by gravity (segment.gravity), scaled
/// by `scale` (Eq. 15), then turned about the vertical and shifted so that the keyframes' visual
/// centres `visual` (map frame) lie on the estimated world positions `estimated` (m; one per
/// keyframe) in the least-squares sense (a planar Procrustes fit). std::invalid_argument when
/// the counts differ or are 0.
Similarity placeSegment(const VisualSegment& segment, const std::vector<Eigen::Vector3d>& visual,
                        const std::vector<Eigen::Vector3d>& estimated, double scale);

/// The mean distance (m) of the keyframe centres `visual` (map frame) placed by `placement` from
/// their true centres `truth` (world, m; one per keyframe, at least one).
double placementError(const Similarity& placement, const std::vector<Eigen::Vector3d>& visual,
                      const std::vector<Eigen::Vector3d>& truth);

/// The RMS distance (m) of the keyframe centres `visual` (map frame) placed by `placement` from
/// the estimate's positions `estimated` (world, m; one per keyframe, at least one): how well
/// Eq. 13 fitted the segment.
double placementResidual(const Similarity& placement, const std::vector<Eigen::Vector3d>& visual,
                         const std::vector<Eigen::Vector3d>& estimated);

/// Maps `frames` (in recording order) segment by segment; `image_of(i)` gives frames[i]'s colour
/// image when the mapper needs it (one at a time: a long recording is not held in memory, and a
/// landed MAV's frames are not read). `grid` gives the regions to fuse onto (none: no fusion);
/// `surface_height(x, y)` the true height of the top surface there (empty: no cloud errors).
std::vector<SegmentResult> mapFromCamera(
    const std::vector<CameraFrame>& frames,
    const std::function<world::RenderedFrame(std::size_t)>& image_of,
    const world::CameraIntrinsics& intrinsics, const GridCells* grid,
    const std::function<double(const Eigen::Vector2d&)>& surface_height,
    const CameraMappingParams& params = {});

/// The true height (m) of the top surface at a floor point, by a ray straight down from 5 m
/// through `caster` (0 where it meets nothing): the truth for the clouds' vertical errors. The
/// caster must outlive the function.
std::function<double(const Eigen::Vector2d&)> trueSurfaceHeight(const world::RayCaster& caster);

}  // namespace ugvmav::planner
