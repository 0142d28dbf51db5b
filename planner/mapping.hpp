// A team's shared maps — occupancy grid, elevated marks, aerial cloud — fed by the robots'
// sensors, with all three kinds of frontier candidates, the MAVs' traversable space, candidate
// dropping, completion, coverage and map-error metrics (the mapping issue, Section III-B).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "planner/aerial_map.hpp"
#include "planner/elevated_map.hpp"
#include "planner/frontiers.hpp"
#include "planner/occupancy_grid.hpp"
#include "sensors/depth.hpp"
#include "sensors/lrf.hpp"
#include "sensors/sonar.hpp"
#include "world/geometry.hpp"
#include "world/ground_truth.hpp"
#include "world/random.hpp"
#include "world/scene.hpp"

namespace ugvmav::planner {

/// Noise on the UGV poses used for mapping (the paper assumes known poses; off by default):
/// each scan is placed with its pose perturbed by Gaussian noise. Metres and radians.
struct PoseNoiseParams {
  bool enabled = false;
  double position_stddev = 0.02;
  double yaw_stddev = 0.01;
  void validate() const;
};

/// The scene keys of the mapping pose noise (planner.pose_noise).
const world::KeyTable<PoseNoiseParams>& poseNoiseKeys();

/// How a run makes its aerial map.
enum class AerialSource {
  Depth,  ///< the active MAVs' downward depth sensors (the default)
  Camera  ///< their down cameras: monocular mapping, Eq. 15 and Eq. 13 (the paper's Section V)
};

/// Every mapping setting. Lengths in m, areas in m².
struct MappingParams {
  /// What the aerial map is made from (planner.aerial_source).
  AerialSource aerial_source = AerialSource::Depth;
  OccupancyParams occupancy;
  FrontierParams frontiers;
  ElevatedParams elevated;
  AerialParams aerial;
  PoseNoiseParams pose_noise;
  /// Passive MAVs' depth points well above the floor also mark elevated area (beyond the
  /// paper; false = the paper's sonar method alone).
  bool passive_depth_detection = true;
  /// Active MAVs' depth frames mark elevated area the same way while their pose is fresh from a
  /// marker fix (beyond the paper).
  bool active_depth_detection = true;
  /// Once no UGV frontier is left, the unknown pockets the LRF could not map and suspected
  /// tables on legs become passive MAV candidates (ElevatedMap::lookCandidates; beyond the
  /// paper; false: only the sonar's elevated region gives them).
  bool look_from_above = true;
  double min_gain = 0.1;        ///< candidates with less gain are dropped
  /// m²: a hole from above (holeCandidates) with less gain is dropped; below min_gain, as a MAV
  /// over the top around it fills a hole on its way.
  double min_hole_gain = 0.02;
  int max_failures = 2;         ///< an allotted target that failed this often is dropped
  double failure_radius = 0.5;  ///< failures within it count for the same target
  double flight_altitude = 1.5;
  double mav_radius = 0.26;    ///< MAV footprint radius for its traversable space
  double mav_clearance = 0.3;  ///< a cloud top within this below the altitude blocks a MAV
  void validate() const;
};

/// The scene keys of the mapping settings (below planner:), frontiers and pose noise included.
const world::KeyTable<MappingParams>& mappingKeys();

/// A target dropped for good, with why.
struct DroppedTarget {
  CandidateKind kind = CandidateKind::Ugv;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  std::string reason;
};

/// One planning iteration's candidates: reachable ones with gain at least min_gain, by kind,
/// and how many were left out as unreachable.
struct FrontierSet {
  std::vector<Candidate> ugv, passive_mav, mav;
  std::size_t unreachable = 0;
  std::vector<Candidate> unreachable_targets;  ///< the aerial candidates no MAV can reach
  /// Wall-clock time of the parts, ms: UGV frontiers with their gains; passive MAV and MAV
  /// frontiers with the MAV traversable space; the cloud's down-sampling and clustering.
  double ugv_ms = 0.0, aerial_ms = 0.0, cloud_ms = 0.0;
  double ugv_detection_ms = 0.0;  ///< the part of ugv_ms before the candidates and gains
  /// ugv, then passive_mav, then mav.
  std::vector<Candidate> all() const;
  bool empty() const { return ugv.empty() && passive_mav.empty() && mav.empty(); }
};

/// Coverage and map error against the ground truth. Fractions in [0, 1], distances in m.
struct MapQuality {
  double coverage_F = 0.0;    ///< known grid cells ∩ F over F
  double coverage_A = 0.0;    ///< cells under a cloud point ∩ A over A
  double map_error_F = 0.0;   ///< known cells contradicting the truth (free vs not F) over known
  double aerial_rms_m = 0.0;  ///< RMS distance of cloud points to the true surfaces
  std::size_t known_cells = 0;
  std::size_t cloud_points = 0;
  /// The elevated region (ElevatedMap::region) against A: see ElevatedAgreement.
  double elevated_precision = 1.0, elevated_recall = 1.0;
  std::size_t elevated_cells = 0;              ///< cells in the elevated region
  std::size_t elevated_full_height_cells = 0;  ///< of them, cells of full-height obstacles
};

/// How a marked elevated region agrees with the ground truth's A.
struct ElevatedAgreement {
  /// Marked cells in A or next to it (8-neighbourhood: one cell of tolerance at A's border)
  /// over the marked cells; 1 when nothing is marked.
  double precision = 1.0;
  double recall = 1.0;  ///< A cells marked over A cells; 1 when A is empty
  std::size_t marked = 0;
  /// Marked cells whose truth is a full-height obstacle (a top at or above flight altitude:
  /// walls, map-image walls, tall cabinets). Counted without tolerance; it should be 0.
  std::size_t full_height = 0;
};

/// Compares `marked` with the truth masks `area` (A) and `full_height`, all row by row over the
/// same `width` x `height` cells. Throws std::invalid_argument for masks of other sizes.
ElevatedAgreement elevatedAgreement(const std::vector<char>& marked, const std::vector<char>& area,
                                    const std::vector<char>& full_height, int width, int height);

/// The maps of one team (all robots share them).
class TeamMap {
 public:
  /// Maps over the scene's bounds and outer walls; `pose_noise_rng` drives the pose noise.
  TeamMap(const world::Scene& scene, const MappingParams& params, world::Rng pose_noise_rng);

  const MappingParams& params() const { return params_; }
  const OccupancyGrid& grid() const { return grid_; }
  const ElevatedMap& elevated() const { return elevated_; }
  AerialMap& aerial() { return aerial_; }
  const AerialMap& aerial() const { return aerial_; }

  /// A UGV's LRF scan from sensor pose X_WS (perturbed first when pose noise is on); `observed`
  /// (optional, one char per grid cell) gets the cells the scan updated set.
  void addScan(const sensors::LaserScan& scan, const Eigen::Isometry3d& X_WS,
               std::vector<char>* observed = nullptr);
  /// A MAV's sonar reading taken at `position` (world, m: the MAV's estimate, whose position
  /// and heading uncertainty are `position_stddev` m and `yaw_stddev` rad; `robots`: the other
  /// MAVs' positions, world m; see ElevatedMap::integrateSonar).
  void addSonar(const sensors::SonarReading& reading, const sensors::SonarParams& sonar,
                const Eigen::Vector2d& position, double position_stddev = 0.0,
                double yaw_stddev = 0.0, const std::vector<Eigen::Vector2d>& robots = {});
  /// A passive MAV's depth frame from optical pose X_WC (its estimate): flat tops well above
  /// the floor become elevated marks when passive_depth_detection is on. Returns the marks made.
  std::size_t addPassiveDepth(const sensors::DepthCloud& cloud, const Eigen::Isometry3d& X_WC);
  /// An active MAV's depth frame from optical pose X_WC (its estimate): joins the aerial map,
  /// except points on surfaces facing sideways (wall and furniture faces are not tops; normals
  /// from the organized frame's neighbouring pixels). A frame with nothing measured straight
  /// below marks the cells there seen and too close (a top closer than the sensor's minimum
  /// range; AerialMap::markTooClose). With `fresh` (its pose fresh from a marker fix) and
  /// active_depth_detection on, its flat tops also become elevated marks as a passive MAV's do.
  std::size_t addActiveDepth(const sensors::DepthCloud& cloud, const Eigen::Isometry3d& X_WC,
                             bool fresh = true);
  /// What an active MAV's camera mapping placed (planner.aerial_source: camera): cloud points
  /// (world, m) join the aerial map as a depth frame's do (each point's cell seen, those above
  /// the floor margin in the cloud). Each view (`corners`: a convex quadrilateral in the floor
  /// plane, world m, counter-clockwise; `samples`: surface points under it, world m) shows the
  /// cells whose centres lie in it and have a sample within `fill_radius` m: they are seen from
  /// above, with the nearest sample's height as their top when that lies above the floor margin
  /// (a sparse feature cloud read as the surface it samples, nearest neighbour). Returns the
  /// points that joined the cloud.
  std::size_t addCameraMap(const std::vector<Eigen::Vector3d>& points,
                           const std::vector<std::array<Eigen::Vector2d, 4>>& corners,
                           const std::vector<std::vector<Eigen::Vector3d>>& samples,
                           double fill_radius);

  /// The team's estimate of the elevated area A (row by row): the elevated region
  /// (ElevatedMap::region, with `suspected` as there) minus its groups that the aerial map shows
  /// too high to map (lowObstacleCells).
  std::vector<char> elevatedArea(std::vector<char>* suspected = nullptr) const;
  /// The cells of elevatedArea() not yet mapped from above (row by row).
  std::vector<char> unmappedElevated() const;
  /// MAV traversable space at flight altitude (row by row): known free ∪ elevated region ∪ cells
  /// whose cloud top lies below altitude − clearance, minus everything within mav_radius of a
  /// blocking cell (occupied and not elevated, or a cloud top at or above altitude − clearance).
  std::vector<char> mavTraversable() const;
  /// UGV traversable space (row by row): known free cells more than the UGV radius
  /// (frontiers.robot_radius) from every occupied cell.
  std::vector<char> ugvTraversable();

  /// All candidates for the robots at these positions (world, m): UGV frontiers reachable from
  /// the UGVs; passive MAV and MAV frontiers reachable in the MAV traversable space from the
  /// MAVs; gain at least min_gain; none near a dropped target of the same kind (UGV frontier
  /// cells within failure_radius of a dropped UGV target are no frontier cells). Checks the
  /// targets noted reached since the last call first (noteReached).
  FrontierSet frontiers(const std::vector<Eigen::Vector2d>& ugvs,
                        const std::vector<Eigen::Vector2d>& mavs);

  /// An allotted target failed (stuck, unreachable): after max_failures failures near the same
  /// place it is dropped for good with this reason. Returns true when it was dropped now.
  bool recordFailure(const Candidate& target, const std::string& reason);
  /// An agent reached `target`. The next frontiers() call checks it: when a candidate of its
  /// kind is still offered within failure_radius of it, the visit did not resolve it (a pocket
  /// the LRF cannot close, a top too close to the depth sensor) and counts a failure there
  /// ("reached, but it stayed a frontier"; dropped for good after max_failures, with those
  /// candidates); otherwise nothing is remembered of it.
  void noteReached(const Candidate& target) { reached_.push_back(target); }
  const std::vector<DroppedTarget>& dropped() const { return dropped_; }
  /// Merges another team's maps of the same scene into this one (distributed exploration: teams
  /// that meet again): grid, elevated marks and aerial map as their mergeFrom say; failure counts
  /// per place the larger; dropped targets united (exact repeats once). Throws
  /// std::invalid_argument for maps of another geometry.
  void mergeFrom(const TeamMap& other);
  /// Whether frontiers() works incrementally (on by default): visibility gains kept while no
  /// cell near them changed, obstacle inflation updated from the changed cells only. Off: all
  /// of it again every call (the benchmark's baseline; the candidates are the same).
  void setIncremental(bool on) { incremental_ = on; }

  /// Coverage and map error against a ground truth over the same cells as the grid (see
  /// truthFor) and the scene's solids.
  MapQuality quality(const world::GroundTruth& truth, const std::vector<world::Solid>& solids);

  /// The ground truth over the grid's cells, for quality().
  static world::GroundTruth truthFor(const world::Scene& scene, const OccupancyGrid& grid,
                                     const world::GroundTruthParams& params);

 private:
  struct Failure {
    CandidateKind kind;
    Eigen::Vector2d position;
    int count;
  };
  bool nearDropped(const Candidate& candidate) const;
  /// Marks elevated the flat tops among `tops` (a frame's upward points, camera frame X_WC):
  /// passiveDepthMarks' cells. Returns how many cells it marked.
  std::size_t markFlatTops(const sensors::DepthCloud& tops, const Eigen::Isometry3d& X_WC);
  /// The grid cells within failure_radius of a dropped UGV target (row by row).
  std::vector<char> closedCells() const;
  /// Counts a failure for each target noted reached that `set` or `held` (candidates held back:
  /// the holes from above) still offers near; removes the candidates near those dropped now.
  void checkReachedTargets(FrontierSet& set, std::vector<Candidate>& held);
  std::vector<char> mavTraversable(const std::vector<char>& region) const;
  /// `region` less its groups too high to map (lowObstacleCells).
  std::vector<char> withoutLowObstacles(std::vector<char> region) const;

  MappingParams params_;
  world::Rng rng_;
  OccupancyGrid grid_;
  ElevatedMap elevated_;
  AerialMap aerial_;
  std::vector<Failure> failures_;
  GainCache gains_;
  InflatedObstacles inflated_;
  bool incremental_ = true;
  std::vector<DroppedTarget> dropped_;
  std::vector<Candidate> reached_;  ///< noted reached, checked by the next frontiers()
};

/// Cells reachable, 4-connected, over `open` (row by row) from the cells of `starts` (world,
/// m); a start's own cell counts even when it is not open.
std::vector<char> reachableCells(const OccupancyGrid& grid, const std::vector<char>& open,
                                 const std::vector<Eigen::Vector2d>& starts);

}  // namespace ugvmav::planner
