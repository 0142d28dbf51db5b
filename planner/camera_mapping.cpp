#include "planner/camera_mapping.hpp"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>

#include "world/numeric.hpp"
#include "world/ray_caster.hpp"

namespace ugvmav::planner {
namespace {

// The rotation that turns unit vector a onto unit vector b by the least angle.
Eigen::Matrix3d turnOnto(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Eigen::Quaterniond::FromTwoVectors(a, b).toRotationMatrix();
}

// Vertical RMS of `points` to the true surface under them, m (0 without a surface function).
double verticalRms(const std::vector<Eigen::Vector3d>& points,
                   const std::function<double(const Eigen::Vector2d&)>& surface_height) {
  if (!surface_height || points.empty()) return 0.0;
  double squares = 0.0;
  for (const auto& p : points) {
    const double e = p.z() - surface_height(p.head<2>());
    squares += e * e;
  }
  return std::sqrt(squares / static_cast<double>(points.size()));
}

// A segment's placement and true rotations, and its weight (keyframes) in a pooled visit.
struct Rotations {
  Eigen::Matrix3d placed, truth;
  double weight = 1.0;
};

// The placement's errors, and the paper's fusion of a placed cloud (out.placed_cloud, with the
// placed and true keyframes when the truth is known) onto the grid's unknown region nearest its
// elevated points: fills out's cloud, counts, RMS, region, PCA and ICP fields.
void fuseOntoRegion(const GridCells* grid,
                    const std::function<double(const Eigen::Vector2d&)>& surface_height,
                    const CameraMappingParams& params, const std::vector<Rotations>& rotations,
                    SegmentResult& out) {
  // The errors against the truth of a correction applied after the placement: the rotation
  // between the corrected placement and the visual trajectory's true similarity, the mean
  // distance of the keyframes it places from their true centres.
  const bool with_truth =
      !out.true_keyframes.empty() && out.true_keyframes.size() == out.placed_keyframes.size();
  auto errors = [&](const Similarity& correction, double& rotation_deg, double& translation) {
    if (!with_truth) return;
    double angles = 0.0, weights = 0.0;
    for (const Rotations& r : rotations) {
      angles += r.weight *
                Eigen::AngleAxisd(r.truth.transpose() * correction.rotation * r.placed).angle();
      weights += r.weight;
    }
    rotation_deg = angles / weights / world::kRadiansPerDegree;
    translation = placementError(correction, out.placed_keyframes, out.true_keyframes);
  };
  errors(Similarity{}, out.rotation_error_deg, out.translation_error);
  out.cloud = out.placed_cloud;
  std::vector<Eigen::Vector3d> elevated;
  for (const Eigen::Vector3d& q : out.placed_cloud)
    if (q.z() > params.elevated_above) elevated.push_back(q);
  out.elevated_points = static_cast<int>(elevated.size());
  out.rms_placed = verticalRms(elevated, surface_height);
  if (grid == nullptr || elevated.size() < 10) return;
  // The paper's fusion of the elevated points onto the nearest unknown region.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : elevated) mean += p.head<2>();
  mean /= static_cast<double>(elevated.size());
  const std::vector<Eigen::Vector2d> region =
      unknownRegionNear(*grid, mean, params.region_reach, params.region_outline);
  out.region_cells = static_cast<int>(region.size());
  const double area = static_cast<double>(region.size()) * grid->resolution * grid->resolution;
  if (region.size() < 10 || area > params.region_max_area) return;
  // The cloud's points over the region (within region_gate of one of its cells; the cloud is
  // placed within a few cm by Eq. 13): a footprint that reaches past the desk's edges also sees
  // its neighbours, and PCA of both together turns the cloud by tens of degrees.
  std::vector<char> near(grid->state.size(), 0);
  const int gate = static_cast<int>(std::ceil(params.region_gate / grid->resolution));
  int column = 0, row = 0;
  for (const Eigen::Vector2d& centre : region) {
    grid->cellOf(centre, column, row);
    for (int r = std::max(0, row - gate); r <= std::min(grid->height - 1, row + gate); ++r)
      for (int c = std::max(0, column - gate); c <= std::min(grid->width - 1, column + gate); ++c)
        near[grid->index(c, r)] = 1;
  }
  std::vector<Eigen::Vector3d> over;
  for (const Eigen::Vector3d& p : elevated)
    if (grid->cellOf(p.head<2>(), column, row) && near[grid->index(column, row)]) over.push_back(p);
  out.region_points = static_cast<int>(over.size());
  if (over.size() < 10) return;
  elevated = std::move(over);
  out.rms_placed = verticalRms(elevated, surface_height);
  // How much of the region the points sample: the share of its cells that hold one. PCA compares
  // the two shapes, which needs a cloud spread over the whole top; a desk's bare wood gives the
  // monocular mapper no features, and its cloud is then the papers on it (docs/mapping.md).
  std::vector<char> covered(grid->state.size(), 0);
  for (const Eigen::Vector3d& p : elevated)
    if (grid->cellOf(p.head<2>(), column, row)) covered[grid->index(column, row)] = 1;
  int covered_cells = 0;
  for (const Eigen::Vector2d& centre : region) {
    grid->cellOf(centre, column, row);
    covered_cells += covered[grid->index(column, row)];
  }
  out.region_coverage = static_cast<double>(covered_cells) / static_cast<double>(region.size());
  // PCA (and ICP after it) are measured in any case; their correction is kept only when the
  // cloud covers the region and the correction is within the limits. PCA compares the shapes'
  // spreads, so it takes the cloud as the region's cells that hold a point, each at the mean of
  // its points (B has one point per cell): features crowd on a desk's papers, and the raw
  // points' mean and spread follow the papers rather than the top; and the few points scattered
  // past the top's edges (within the gate) would widen the cloud by a tenth.
  std::vector<Eigen::Vector3d> cell_means;
  {
    std::vector<int> slot(grid->state.size(), -1);
    for (const Eigen::Vector2d& centre : region) {
      grid->cellOf(centre, column, row);
      slot[grid->index(column, row)] = -2;  // a region cell without a point yet
    }
    std::vector<int> counts;
    for (const Eigen::Vector3d& p : elevated) {
      if (!grid->cellOf(p.head<2>(), column, row)) continue;
      int& k = slot[grid->index(column, row)];
      if (k == -1) continue;  // outside the region
      if (k == -2) {
        k = static_cast<int>(cell_means.size());
        cell_means.emplace_back(Eigen::Vector3d::Zero());
        counts.push_back(0);
      }
      cell_means[static_cast<std::size_t>(k)] += p;
      ++counts[static_cast<std::size_t>(k)];
    }
    for (std::size_t k = 0; k < cell_means.size(); ++k)
      cell_means[k] /= static_cast<double>(counts[k]);
  }
  if (cell_means.size() < 3) return;
  // ICP alone, from the placement (no PCA): what the region adds to Eq. 13.
  const Similarity icp_alone =
      refineSymmetric(cell_means, region, Similarity{}, true, out.icp_alone_converged);
  errors(icp_alone, out.icp_alone_rotation_error_deg, out.icp_alone_translation_error);
  out.pca = alignPca(cell_means, region);
  const Similarity pca = out.pca.similarity();
  std::vector<Eigen::Vector3d> after_pca, after_icp;
  for (const auto& p : elevated) after_pca.push_back(pca.apply(p));
  out.rms_pca = verticalRms(after_pca, surface_height);
  errors(pca, out.pca_rotation_error_deg, out.pca_translation_error);
  // ICP after PCA, both ways and with a scale, on the same cell means: PCA's scale is a
  // percent or two off, and the paper's similarity scales heights too.
  const Similarity icp = refineSymmetric(cell_means, region, pca, true, out.icp_converged);
  for (const auto& p : elevated) after_icp.push_back(icp.apply(p));
  out.rms_icp = verticalRms(after_icp, surface_height);
  errors(icp, out.icp_rotation_error_deg, out.icp_translation_error);
  out.pca_measured = true;
  if (out.region_coverage < params.pca_min_coverage) {
    out.pca_refused = true;
    out.refusal =
        fmt::format("the cloud covers {:.0f} % of the region", 100.0 * out.region_coverage);
    return;
  }
  if (std::abs(out.pca.scale - 1.0) > params.pca_max_scale_change ||
      std::abs(out.pca.rotation) > params.pca_max_turn_deg * world::kRadiansPerDegree) {
    out.pca_refused = true;
    out.refusal = fmt::format("θ {:.1f}°, s {:.2f}", out.pca.rotation / world::kRadiansPerDegree,
                              out.pca.scale);
    return;
  }
  out.fused = true;
  out.cloud.clear();
  for (const Eigen::Vector3d& q : out.placed_cloud) out.cloud.push_back(icp.apply(q));
}

SegmentResult finish(const MonocularMapper& mapper, const std::vector<CameraFrame>& frames,
                     const std::vector<std::size_t>& used, const std::string& ended,
                     const GridCells* grid,
                     const std::function<double(const Eigen::Vector2d&)>& surface_height,
                     const CameraMappingParams& params) {
  SegmentResult out;
  const VisualSegment& segment = mapper.segment();
  out.first_frame = frames[used.front()].index;
  out.last_frame = frames[used.back()].index;
  out.frames = static_cast<int>(used.size());
  out.keyframes = static_cast<int>(segment.keyframes.size());
  std::vector<Eigen::Vector3d> kept;
  for (std::size_t i = 0; i < segment.points.size(); ++i)
    if (segment.observations[i] >= params.min_observations) kept.push_back(segment.points[i]);
  out.points = static_cast<int>(kept.size());
  out.ended = ended;
  if (out.keyframes < params.min_keyframes) return out;
  // Keyframes: visual centres, the estimate's world positions, the true ones.
  std::vector<Eigen::Vector3d> visual, estimated, truth;
  Eigen::Matrix3d turns = Eigen::Matrix3d::Zero();
  for (const VisualKeyframe& keyframe : segment.keyframes) {
    const CameraFrame& frame = frames[used[static_cast<std::size_t>(keyframe.frame)]];
    visual.push_back(keyframe.X_MC.translation());
    estimated.push_back(frame.estimated_position);
    if (frame.truth) {
      truth.push_back(frame.truth->translation());
      // The map-to-world rotation this keyframe's orientation implies.
      turns += frame.truth->linear() * keyframe.X_MC.linear().transpose();
    }
  }
  out.scale = estimateScale(visual, estimated, params.scale_baseline);
  if (out.scale.scale <= 0.0) return out;
  const Similarity placed = placeSegment(segment, visual, estimated, out.scale.scale);
  const bool with_truth = truth.size() == visual.size() && truth.size() >= 3;
  const Similarity best = with_truth ? alignSimilarity(visual, truth) : Similarity{};
  if (with_truth) {
    out.true_scale = best.scale;
    // The true rotation from the keyframes' orientations (their chordal mean): the centres alone
    // leave it open when they lie near a line (a segment along one lawnmower line), where
    // alignSimilarity can turn the trajectory about that line by anything.
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(turns, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d sign = Eigen::Matrix3d::Identity();
    if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) sign(2, 2) = -1;
    out.true_rotation = svd.matrixU() * sign * svd.matrixV().transpose();
    for (const Eigen::Vector3d& v : visual) out.placed_keyframes.push_back(placed.apply(v));
    out.true_keyframes = truth;
  }
  out.placed = true;
  out.placement_residual = placementResidual(placed, visual, estimated);
  out.placed_rotation = placed.rotation;
  for (const Eigen::Vector3d& p : kept) out.placed_cloud.push_back(placed.apply(p));
  fuseOntoRegion(grid, surface_height, params, {{out.placed_rotation, out.true_rotation, 1.0}},
                 out);
  return out;
}

}  // namespace

SegmentResult fuseVisit(const std::vector<SegmentResult>& segments, const GridCells* grid,
                        const std::function<double(const Eigen::Vector2d&)>& surface_height,
                        const CameraMappingParams& params) {
  SegmentResult out;
  const SegmentResult* main = nullptr;
  std::vector<Rotations> rotations;
  bool with_truth = true;
  auto pooled = [&params](const SegmentResult& segment) {
    return segment.placed && segment.scale.pairs - segment.scale.rejected >= params.min_scale_pairs;
  };
  for (const SegmentResult& segment : segments) {
    if (!pooled(segment)) continue;
    if (main == nullptr || segment.keyframes > main->keyframes) main = &segment;
    with_truth = with_truth && !segment.true_keyframes.empty();
  }
  if (main == nullptr) return out;
  out.first_frame = main->first_frame;
  out.last_frame = main->last_frame;
  out.ended = main->ended;
  out.scale = main->scale;
  out.true_scale = main->true_scale;
  out.placed = true;
  out.placed_rotation = main->placed_rotation;
  out.true_rotation = main->true_rotation;
  for (const SegmentResult& segment : segments) {
    if (!pooled(segment)) continue;
    out.frames += segment.frames;
    out.keyframes += segment.keyframes;
    out.points += segment.points;
    out.placed_cloud.insert(out.placed_cloud.end(), segment.placed_cloud.begin(),
                            segment.placed_cloud.end());
    if (with_truth) {
      out.placed_keyframes.insert(out.placed_keyframes.end(), segment.placed_keyframes.begin(),
                                  segment.placed_keyframes.end());
      out.true_keyframes.insert(out.true_keyframes.end(), segment.true_keyframes.begin(),
                                segment.true_keyframes.end());
    }
    rotations.push_back(
        {segment.placed_rotation, segment.true_rotation, static_cast<double>(segment.keyframes)});
  }
  fuseOntoRegion(grid, surface_height, params, rotations, out);
  return out;
}

Similarity placeSegment(const VisualSegment& segment, const std::vector<Eigen::Vector3d>& visual,
                        const std::vector<Eigen::Vector3d>& estimated, double scale) {
  if (visual.size() != estimated.size() || visual.empty())
    throw std::invalid_argument("placeSegment: one estimated position per keyframe");
  // Eq. 13: level by gravity, then the yaw and shift that put the scaled keyframes on the
  // estimated positions (a planar Procrustes fit).
  const Eigen::Matrix3d level =
      segment.gravity ? turnOnto(segment.gravity->normalized(), -Eigen::Vector3d::UnitZ())
                      : Eigen::Matrix3d::Identity();
  std::vector<Eigen::Vector3d> levelled;
  Eigen::Vector3d mean_levelled = Eigen::Vector3d::Zero(), mean_estimated = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < visual.size(); ++i) {
    levelled.push_back(scale * (level * visual[i]));
    mean_levelled += levelled.back();
    mean_estimated += estimated[i];
  }
  mean_levelled /= static_cast<double>(visual.size());
  mean_estimated /= static_cast<double>(visual.size());
  double cross = 0.0, dot = 0.0;
  for (std::size_t i = 0; i < visual.size(); ++i) {
    const Eigen::Vector2d a = (levelled[i] - mean_levelled).head<2>();
    const Eigen::Vector2d b = (estimated[i] - mean_estimated).head<2>();
    cross += a.x() * b.y() - a.y() * b.x();
    dot += a.dot(b);
  }
  const Eigen::Matrix3d yaw =
      Eigen::AngleAxisd(std::atan2(cross, dot), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Similarity placed;
  placed.scale = scale;
  placed.rotation = yaw * level;
  placed.translation = mean_estimated - yaw * mean_levelled;
  return placed;
}

double placementResidual(const Similarity& placement, const std::vector<Eigen::Vector3d>& visual,
                         const std::vector<Eigen::Vector3d>& estimated) {
  if (visual.size() != estimated.size() || visual.empty())
    throw std::invalid_argument("placementResidual: one estimated position per keyframe");
  double squares = 0.0;
  for (std::size_t i = 0; i < visual.size(); ++i)
    squares += (placement.apply(visual[i]) - estimated[i]).squaredNorm();
  return std::sqrt(squares / static_cast<double>(visual.size()));
}

double placementError(const Similarity& placement, const std::vector<Eigen::Vector3d>& visual,
                      const std::vector<Eigen::Vector3d>& truth) {
  if (visual.size() != truth.size() || visual.empty())
    throw std::invalid_argument("placementError: one true centre per keyframe");
  double sum = 0.0;
  for (std::size_t i = 0; i < visual.size(); ++i)
    sum += (placement.apply(visual[i]) - truth[i]).norm();
  return sum / static_cast<double>(visual.size());
}

std::vector<SegmentResult> mapFromCamera(
    const std::vector<CameraFrame>& frames,
    const std::function<world::RenderedFrame(std::size_t)>& image_of,
    const world::CameraIntrinsics& intrinsics, const GridCells* grid,
    const std::function<double(const Eigen::Vector2d&)>& surface_height,
    const CameraMappingParams& params) {
  std::vector<SegmentResult> results;
  std::unique_ptr<MonocularMapper> mapper;
  std::vector<std::size_t> used;  // the frames fed to the current mapper
  auto close = [&](const std::string& ended) {
    if (mapper && !used.empty() && mapper->initialised())
      results.push_back(finish(*mapper, frames, used, ended, grid, surface_height, params));
    mapper.reset();
    used.clear();
  };
  double period = 0.0;
  if (frames.size() >= 2) period = frames[1].stamp - frames[0].stamp;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const CameraFrame& frame = frames[i];
    if (frame.estimated_position.z() < params.flying_height) {
      close("landed");
      continue;
    }
    if (!used.empty() && period > 0.0 && frame.stamp - frames[used.back()].stamp > 2.5 * period)
      close("gap");
    if (!mapper) mapper = std::make_unique<MonocularMapper>(intrinsics, params.monocular);
    used.push_back(i);
    mapper->addFrame(image_of(i), frame.stamp, frame.gravity);
    if (mapper->lost()) {
      used.pop_back();  // the frame that lost it is not the segment's
      close("lost: " + mapper->lostReason());
    }
  }
  close("end");
  return results;
}

std::function<double(const Eigen::Vector2d&)> trueSurfaceHeight(const world::RayCaster& caster) {
  return [&caster](const Eigen::Vector2d& xy) {
    world::Ray ray;
    ray.origin = Eigen::Vector3f(static_cast<float>(xy.x()), static_cast<float>(xy.y()), 5.0f);
    ray.direction = Eigen::Vector3f(0.0f, 0.0f, -1.0f);
    ray.range_max = 10.0f;
    std::vector<world::RayHit> hits;
    caster.cast({ray}, hits, -1);
    return hits.empty() || hits[0].kind == world::HitKind::Miss
               ? 0.0
               : 5.0 - static_cast<double>(hits[0].range);
  };
}

}  // namespace ugvmav::planner
