#include "planner/run_recorder.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "planner/task.hpp"
#include "world/numeric.hpp"

namespace ugvmav::planner {
namespace {

}  // namespace

double meanDistancePerAgent(const robots::Fleet& fleet) {
  double total = 0.0;
  for (const auto& agent : fleet.agents()) total += agent->state().distance.total();
  return fleet.agents().empty() ? 0.0 : total / fleet.agents().size();
}

RunRecorder::RunRecorder(std::vector<char> free_floor, std::vector<char> elevated,
                         std::size_t agents)
    : free_floor_(std::move(free_floor)), elevated_truth_(std::move(elevated)) {
  if (free_floor_.size() != elevated_truth_.size())
    throw std::invalid_argument("RunRecorder: the F and A masks differ in size");
  for (std::size_t i = 0; i < free_floor_.size(); ++i) {
    free_floor_total_ += free_floor_[i] != 0;
    elevated_total_ += elevated_truth_[i] != 0;
  }
  observed_.assign(agents, std::vector<char>(free_floor_.size(), 0));
}

double RunRecorder::coverageF(const std::vector<const TeamMap*>& maps) const {
  std::size_t known = 0;
  const std::size_t cells = free_floor_.size();
  for (std::size_t i = 0; i < cells; ++i) {
    if (!free_floor_[i]) continue;
    for (const TeamMap* map : maps) {
      if (map->grid().states()[i] != CellState::Unknown) {
        ++known;
        break;
      }
    }
  }
  return free_floor_total_ ? static_cast<double>(known) / free_floor_total_ : 0.0;
}

MapQuality RunRecorder::quickQuality(const std::vector<const TeamMap*>& maps) const {
  MapQuality quality;
  const OccupancyGrid& grid = maps.front()->grid();
  std::size_t free_known = 0, elevated_seen = 0, contradictions = 0;
  for (int row = 0; row < grid.height(); ++row) {
    for (int column = 0; column < grid.width(); ++column) {
      const std::size_t i = static_cast<std::size_t>(row) * grid.width() + column;
      const TeamMap* surest = maps.front();
      bool top = false;
      for (const TeamMap* map : maps) {
        if (std::abs(map->grid().logOdds(column, row)) >
            std::abs(surest->grid().logOdds(column, row)))
          surest = map;
        top = top || map->aerial().hasTop(column, row);
      }
      if (elevated_truth_[i]) elevated_seen += top;
      const CellState state = surest->grid().state(column, row);
      if (state == CellState::Unknown) continue;
      ++quality.known_cells;
      free_known += free_floor_[i] != 0;
      contradictions += (state == CellState::Free) != (free_floor_[i] != 0);
    }
  }
  quality.coverage_F =
      free_floor_total_ ? static_cast<double>(free_known) / free_floor_total_ : 0.0;
  quality.coverage_A = elevated_total_ ? static_cast<double>(elevated_seen) / elevated_total_ : 0.0;
  quality.map_error_F =
      quality.known_cells ? static_cast<double>(contradictions) / quality.known_cells : 0.0;
  return quality;
}

void RunRecorder::recordCoverage(double time, double coverage_F, double distance_per_agent) {
  if (!t90_ && coverage_F >= 0.90) {
    t90_ = time;
    distance_at_90_ = distance_per_agent;
  }
  if (!t99_ && coverage_F >= 0.99) {
    t99_ = time;
    distance_at_99_ = distance_per_agent;
  }
}

void RunRecorder::sampleFleet(const robots::Fleet& fleet, const std::vector<int>& team_ids) {
  const double now = fleet.time();
  const auto& agents = fleet.agents();
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const robots::Agent& agent = *agents[i];
    TrajectorySample sample;
    sample.time = now;
    sample.agent = static_cast<int>(i);
    const Eigen::Isometry3d pose = agent.pose();
    sample.position = pose.translation();
    sample.yaw = world::yawOf(pose);
    if (agent.kind() == robots::RobotKind::Mav) {
      sample.role = agent.state().role == robots::MavRole::Active ? "active" : "passive";
      sample.estimate = agent.estimate().pose().translation();
    } else {
      sample.estimate = sample.position;
    }
    sample.team = team_ids[i];
    // A real MAV's error is not known (its body stands at its estimate).
    addSample(sample, agent.kind() == robots::RobotKind::Mav && !fleet.isReal(i));
  }
}

void RunRecorder::addSample(const TrajectorySample& sample, bool mav) {
  if (mav) {
    const double error = (sample.estimate - sample.position).norm();
    pose_error_sum_ += error;
    pose_error_max_ = std::max(pose_error_max_, error);
    ++pose_error_samples_;
  }
  trajectories_.push_back(sample);
}

double RunRecorder::poseErrorMean() const {
  return pose_error_samples_ ? pose_error_sum_ / pose_error_samples_ : 0.0;
}

const std::vector<char>& RunRecorder::observed(int agent) const {
  return observed_.at(static_cast<std::size_t>(agent));
}

std::vector<char>& RunRecorder::observed(int agent) {
  return observed_.at(static_cast<std::size_t>(agent));
}

double RunRecorder::overlapRatio() const {
  std::size_t sum = 0, united = 0;
  const std::size_t cells = free_floor_.size();
  for (std::size_t c = 0; c < cells; ++c) {
    std::size_t count = 0;
    for (const std::vector<char>& mask : observed_) count += mask[c] != 0;
    sum += count;
    united += count > 0;
  }
  return united ? static_cast<double>(sum) / united - 1.0 : 0.0;
}

void RunRecorder::countAllocation(const std::string& status, int violations) {
  if (status == "fallback" || status == "infeasible") ++ip_fallbacks_;
  if (violations > 0) violations_ += violations;
}

const IterationRecord& RunRecorder::addIteration(IterationRecord record, const robots::Fleet& fleet,
                                                 const MapQuality& quality) {
  const auto& agents = fleet.agents();
  record.coverage_F = quality.coverage_F;
  record.coverage_A = quality.coverage_A;
  record.map_error_F = quality.map_error_F;
  double distance = 0.0, pose_error = 0.0;
  int mavs = 0;
  for (std::size_t i = 0; i < agents.size(); ++i) {
    distance += agents[i]->state().distance.total();
    record.safety_stops += agents[i]->state().safety_stops;
    record.yields += agents[i]->state().yields;
    record.reroutes += agents[i]->state().reroutes;
    if (agents[i]->kind() == robots::RobotKind::Mav && !fleet.isReal(i)) {
      pose_error += (estimatedPosition(*agents[i]) - agents[i]->pose().translation()).norm();
      ++mavs;
    }
  }
  record.distance_total = distance;
  record.mav_pose_error = mavs ? pose_error / mavs : 0.0;
  record.collisions = static_cast<int>(fleet.collisions().size());
  record.role_transitions = static_cast<int>(fleet.transitions().size());
  record.ip_fallbacks = ip_fallbacks_;
  iterations_.push_back(std::move(record));
  return iterations_.back();
}

}  // namespace ugvmav::planner
