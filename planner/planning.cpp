#include "planner/planning.hpp"
#include "world/numeric.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace ugvmav::planner {
namespace {

}  // namespace

const world::KeyTable<PlanningParams>& planningKeys() {
  using K = world::KeyMaker<PlanningParams>;
  using world::Range;
  static const world::KeyTable<PlanningParams> keys = {
      K::choice("constraints", {"full", "relaxed"},
                "full: the paper's integer program; relaxed: no heterogeneous couplings, the "
                "generic multi-robot program of the paper's Fig. 4h-i",
                [](auto& s) -> auto& { return s.relaxed; }),
      K::number("resolution", Range::closed(0.05, 2), "m",
                "cell of the distance fields, a whole multiple of the 0.05 m map cell",
                [](auto& s) -> auto& { return s.resolution; }),
      K::number("min_distance_ugv", Range::closedOpen(0, 100), "m",
                "C_G: minimum distance between targets allotted to UGVs",
                [](auto& s) -> auto& { return s.min_distance_ugv; }),
      K::number("min_distance_mav", Range::closedOpen(0, 100), "m",
                "C_Q: minimum distance between targets allotted to MAVs",
                [](auto& s) -> auto& { return s.min_distance_mav; }),
      K::number("distance_floor", Range::closedOpen(0.01, 100), "m",
                "path lengths are clamped below to this",
                [](auto& s) -> auto& { return s.distance_floor; }),
      K::number("join_gain", Range::openClosed(0, 1000), "m²",
                "the gain of an active MAV's joining a UGV (the ha term is join_gain over the "
                "MAV's path to it; the paper's objective has 1)",
                [](auto& s) -> auto& { return s.join_gain; }),
  };
  return keys;
}

void PlanningParams::validate() const {
  world::checkKeyRanges(planningKeys(), *this, "planner");
  world::checkRange("planner.assumed_elevated_height", assumed_elevated_height,
                    world::Range::open(0, 10));
}

VisibilityModel::VisibilityModel(const TeamMap& map, const sensors::MarkerParams& marker,
                                 double flight_altitude, double mav_body_height,
                                 double assumed_elevated_height)
    : map_(map),
      tracker_(marker),
      marker_height_(flight_altitude - 0.5 * mav_body_height),
      assumed_height_(assumed_elevated_height),
      region_(map.elevated().region(map.grid())) {}

bool VisibilityModel::visible(const Eigen::Vector2d& ugv, const Eigen::Vector2d& mav) const {
  const Eigen::Vector3d marker(mav.x(), mav.y(), marker_height_);
  // The MAV's yaw is not known ahead: take it facing the UGV (the marker is square).
  const double yaw = std::atan2(ugv.y() - mav.y(), ugv.x() - mav.x());
  const sensors::MarkerDetection geometry = tracker_.geometry(ugv, marker, yaw);
  if (!geometry.visible) return false;
  const Eigen::Vector3d camera = geometry.camera_pose.translation();
  const OccupancyGrid& grid = map_.grid();
  const double length = (marker.head<2>() - camera.head<2>()).norm();
  const double step = 0.5 * grid.resolution();
  int own_column = 0, own_row = 0, mav_column = 0, mav_row = 0;
  grid.cellOf(camera.head<2>(), own_column, own_row);
  grid.cellOf(mav, mav_column, mav_row);
  for (double travelled = step; travelled < length; travelled += step) {
    const double t = travelled / length;
    const Eigen::Vector3d point = camera + t * (marker - camera);
    int column = 0, row = 0;
    if (!grid.cellOf(point.head<2>(), column, row)) return false;
    if ((column == own_column && row == own_row) || (column == mav_column && row == mav_row))
      continue;
    const std::size_t i = static_cast<std::size_t>(row) * grid.width() + column;
    const CellState state = grid.state(column, row);
    const AerialMap& aerial = map_.aerial();
    if (aerial.hasTop(column, row) && point.z() <= aerial.top(column, row)) return false;
    if (region_[i]) {
      if (!aerial.hasTop(column, row) && point.z() <= assumed_height_) return false;
      continue;
    }
    if (state == CellState::Occupied || state == CellState::Unknown) return false;
  }
  return true;
}

AllocationInstance buildInstance(TeamMap& map, const std::vector<AllocationAgent>& agents,
                                 const FrontierSet& frontiers, const VisibilityModel& visibility,
                                 const PlanningParams& params, PlanningTimes* times,
                                 PlanningSpaces* spaces, world::ThreadPool* pool) {
  params.validate();
  AllocationInstance instance;
  instance.agents = agents;
  instance.min_distance_ugv = params.min_distance_ugv;
  instance.min_distance_mav = params.min_distance_mav;
  instance.distance_floor = params.distance_floor;
  instance.join_gain = params.join_gain;
  instance.relaxed = params.relaxed;
  for (const Candidate& candidate : frontiers.ugv)
    instance.targets.push_back(AllocationTarget{false, candidate.position, candidate.gain});
  for (const auto* list : {&frontiers.passive_mav, &frontiers.mav}) {
    for (const Candidate& candidate : *list)
      instance.targets.push_back(AllocationTarget{true, candidate.position, candidate.gain});
  }
  auto start = std::chrono::steady_clock::now();
  const std::size_t n = agents.size();
  std::vector<Eigen::Vector2d> ugv_goals, mav_goals;
  for (const AllocationTarget& target : instance.targets)
    (target.mav ? mav_goals : ugv_goals).push_back(target.position);
  for (const AllocationAgent& agent : agents) {
    if (agent.role == AgentRole::Ugv) mav_goals.push_back(agent.position);  // for D(u, m)
  }
  const PlanningGrid ugv_grid = coarsen(map.grid(), map.ugvTraversable(), params.resolution);
  const PlanningGrid mav_grid = coarsen(map.grid(), map.mavTraversable(), params.resolution);
  instance.distance.assign(
      n, std::vector<double>(instance.targets.size(), AllocationInstance::kUnreachable));
  instance.agent_distance.assign(n, std::vector<double>(n, AllocationInstance::kUnreachable));
  // Each agent's field fills only its own rows.
  auto fieldOf = [&](std::size_t a) {
    const bool mav = agents[a].role != AgentRole::Ugv;
    const DistanceField field(mav ? mav_grid : ugv_grid, agents[a].position,
                              mav ? mav_goals : ugv_goals);
    for (std::size_t j = 0; j < instance.targets.size(); ++j) {
      if (instance.targets[j].mav == mav)
        instance.distance[a][j] = field.at(instance.targets[j].position);
    }
    if (!mav) return;
    for (std::size_t u = 0; u < n; ++u) {
      if (agents[u].role == AgentRole::Ugv)
        instance.agent_distance[a][u] = field.at(agents[u].position);
    }
  };
  if (pool) {
    pool->parallelFor(n, fieldOf);
  } else {
    for (std::size_t a = 0; a < n; ++a) fieldOf(a);
  }
  if (times) times->distances_ms = world::millisecondsSince(start);
  start = std::chrono::steady_clock::now();
  for (std::size_t q = 0; q < instance.targets.size(); ++q) {
    if (!instance.targets[q].mav) continue;
    for (std::size_t g = 0; g < instance.targets.size(); ++g) {
      if (instance.targets[g].mav) continue;
      if (visibility.visible(instance.targets[g].position, instance.targets[q].position))
        instance.ff.emplace_back(static_cast<int>(g), static_cast<int>(q));
    }
    for (std::size_t u = 0; u < n; ++u) {
      if (agents[u].role == AgentRole::Ugv &&
          visibility.visible(agents[u].position, instance.targets[q].position))
        instance.cf.emplace_back(static_cast<int>(u), static_cast<int>(q));
    }
  }
  if (times) times->visibility_ms = world::millisecondsSince(start);
  if (spaces) {
    spaces->ugv = ugv_grid;
    spaces->mav = mav_grid;
  }
  return instance;
}

}  // namespace ugvmav::planner
