#include "planner/map_fusion.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "world/random.hpp"

namespace planner = ugvmav::planner;
namespace world = ugvmav::world;

namespace {

// Uniform samples of a desk top: a w x d rectangle at `centre` turned by `yaw`, at height h.
std::vector<Eigen::Vector3d> desk(world::Rng& rng, int count, const Eigen::Vector2d& centre,
                                  double yaw, double w = 1.6, double d = 0.8, double h = 0.75) {
  std::vector<Eigen::Vector3d> points;
  const Eigen::Rotation2Dd turn(yaw);
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector2d local((rng.uniform() - 0.5) * w, (rng.uniform() - 0.5) * d);
    const Eigen::Vector2d p = centre + turn * local;
    points.emplace_back(p.x(), p.y(), h);
  }
  return points;
}

}  // namespace

TEST_CASE("PCA fusion puts a scaled, turned and shifted desk cloud back on its region",
          "[fusion]") {
  world::Rng rng(4);
  // B: the grid's region (the desk's footprint), sampled; A: the aerial cloud of the same desk,
  // 10 % too large, turned by 8 degrees and 0.25 m off, with 1 cm of noise.
  // (The region is the grid's cells, 5 cm apart; the cloud's points fall anywhere on the desk.)
  std::vector<Eigen::Vector2d> region;
  const Eigen::Rotation2Dd desk_turn(0.2);
  for (double x = -0.775; x < 0.8; x += 0.05)
    for (double y = -0.375; y < 0.4; y += 0.05)
      region.push_back(Eigen::Vector2d(5.8, 1.4) + desk_turn * Eigen::Vector2d(x, y));
  std::vector<Eigen::Vector3d> cloud;
  const double wrong_scale = 1.1, wrong_turn = 8.0 * M_PI / 180;
  const Eigen::Vector2d wrong_shift(0.2, -0.15);
  for (const auto& p : desk(rng, 1000, {5.8, 1.4}, 0.2)) {
    const Eigen::Vector2d centred = p.head<2>() - Eigen::Vector2d(5.8, 1.4);
    const Eigen::Vector2d moved = Eigen::Vector2d(5.8, 1.4) + wrong_shift +
                                  wrong_scale * (Eigen::Rotation2Dd(wrong_turn) * centred);
    cloud.emplace_back(moved.x() + 0.01 * rng.gaussian(), moved.y() + 0.01 * rng.gaussian(),
                       wrong_scale * p.z());
  }
  const planner::PlanarAlignment pca = planner::alignPca(cloud, region);
  CHECK(pca.rotation == Approx(-wrong_turn).margin(2.0 * M_PI / 180));
  CHECK(pca.scale == Approx(1.0 / wrong_scale).epsilon(0.03));
  // Where the cloud's corners of the desk land: within 5 cm of the truth.
  const planner::Similarity fused = pca.similarity();
  double worst = 0.0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    // (Undo the known error to find each point's true place.)
    const Eigen::Vector2d moved = cloud[i].head<2>() - Eigen::Vector2d(5.8, 1.4) - wrong_shift;
    const Eigen::Vector2d truth =
        Eigen::Vector2d(5.8, 1.4) + (Eigen::Rotation2Dd(-wrong_turn) * moved) / wrong_scale;
    worst = std::max(worst, (fused.apply(cloud[i]).head<2>() - truth).norm());
  }
  INFO("PCA: rotation " << pca.rotation << " rad, scale " << pca.scale << ", worst " << worst);
  CHECK(worst < 0.06);
  CHECK(fused.apply(cloud[0]).z() == Approx(0.75).epsilon(0.03));
  // The paper's eigenvalue ratio is a squared scale: it overshoots the correction.
  const planner::PlanarAlignment paper =
      planner::alignPca(cloud, region, planner::PcaScale::EigenvalueRatio);
  CHECK(paper.scale == Approx(pca.scale * pca.scale).epsilon(1e-9));
  // ICP both ways with a scale keeps it there (it must not make it worse).
  bool converged = false;
  const planner::Similarity refined =
      planner::refineSymmetric(cloud, region, fused, true, converged);
  CHECK(converged);
  double mean_before = 0.0, mean_after = 0.0;
  const Eigen::Vector2d centre(5.8, 1.4);
  for (const auto& p : cloud) {
    mean_before += (fused.apply(p).head<2>() - centre).norm();
    mean_after += (refined.apply(p).head<2>() - centre).norm();
  }
  CHECK(std::abs(mean_after - mean_before) / static_cast<double>(cloud.size()) < 0.02);
  CHECK_THROWS_AS(planner::alignPca({}, region), std::invalid_argument);
}

TEST_CASE("ICP corrects a small residual turn and shift of a desk's outline", "[fusion]") {
  // Points along a desk's edges (the outline an aerial cloud sees best), turned 3 degrees and
  // 4 cm off; the region's outline sampled densely.
  std::vector<Eigen::Vector2d> outline;
  for (int i = 0; i <= 160; ++i) {
    const double x = -0.8 + 0.01 * i;
    outline.emplace_back(x, -0.4);
    outline.emplace_back(x, 0.4);
  }
  for (int i = 0; i <= 80; ++i) {
    const double y = -0.4 + 0.01 * i;
    outline.emplace_back(-0.8, y);
    outline.emplace_back(0.8, y);
  }
  std::vector<Eigen::Vector3d> cloud;
  const Eigen::Rotation2Dd turn(3.0 * M_PI / 180);
  for (std::size_t i = 0; i < outline.size(); i += 3) {
    const Eigen::Vector2d p = turn * outline[i] + Eigen::Vector2d(0.04, -0.03);
    cloud.emplace_back(p.x(), p.y(), 0.75);
  }
  bool converged = false;
  const planner::Similarity refined =
      planner::refineSymmetric(cloud, outline, planner::Similarity{}, false, converged, 100, 0.2);
  REQUIRE(converged);
  CHECK(refined.scale == 1.0);
  double worst = 0.0;
  for (std::size_t i = 0, k = 0; i < outline.size(); i += 3, ++k)
    worst = std::max(worst, (refined.apply(cloud[k]).head<2>() - outline[i]).norm());
  INFO("worst after ICP " << worst);
  CHECK(worst < 0.01);
}

TEST_CASE("ICP both ways sizes and centres a cloud inside a filled region", "[fusion]") {
  // B: a desk's region, one point per 5 cm cell; A: 1,500 points anywhere on the desk but a
  // corner (a cloud that left some cells out), 3 % too large, turned 1 degree and 4 cm off.
  world::Rng rng(7);
  const Eigen::Vector2d centre(3.4, 1.4);
  std::vector<Eigen::Vector2d> region;
  for (double x = -0.775; x < 0.8; x += 0.05)
    for (double y = -0.375; y < 0.4; y += 0.05) region.push_back(centre + Eigen::Vector2d(x, y));
  std::vector<Eigen::Vector3d> cloud, truth;
  const Eigen::Rotation2Dd turn(1.0 * M_PI / 180);
  while (cloud.size() < 1500) {
    const Eigen::Vector2d local(1.6 * rng.uniform() - 0.8, 0.8 * rng.uniform() - 0.4);
    if (local.x() > 0.6 && local.y() > 0.2) continue;  // the corner no feature was found on
    const Eigen::Vector2d moved = centre + Eigen::Vector2d(0.04, -0.02) + 1.03 * (turn * local);
    cloud.emplace_back(moved.x(), moved.y(), 0.75);
    truth.emplace_back(centre.x() + local.x(), centre.y() + local.y(), 0.75);
  }
  auto meanError = [&](const planner::Similarity& s) {
    double sum = 0.0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      sum += (s.apply(cloud[i]).head<2>() - truth[i].head<2>()).norm();
    return sum / static_cast<double>(cloud.size());
  };
  bool converged = false;
  const planner::Similarity sized =
      planner::refineSymmetric(cloud, region, planner::Similarity{}, true, converged);
  REQUIRE(converged);
  INFO("before " << meanError(planner::Similarity{}) << " m, after " << meanError(sized)
                 << " m, scale " << sized.scale);
  CHECK(meanError(planner::Similarity{}) > 0.04);
  // (The left-out corner's cells pull the cloud a little towards them: 1.9 cm here.)
  CHECK(meanError(sized) < 0.5 * meanError(planner::Similarity{}));
  CHECK(meanError(sized) < 0.025);
  CHECK(sized.scale == Approx(1.0 / 1.03).epsilon(0.015));
  // Without a scale it still brings the cloud closer, within what the scale leaves.
  const planner::Similarity rigid =
      planner::refineSymmetric(cloud, region, planner::Similarity{}, false, converged);
  CHECK(rigid.scale == 1.0);
  CHECK(meanError(rigid) < meanError(planner::Similarity{}));
  // Too few points: the initial correction back, not converged.
  CHECK(planner::refineSymmetric({}, region, sized, true, converged).scale == sized.scale);
  CHECK_FALSE(converged);
}
