#include "planner/team_manager.hpp"

#include <algorithm>
#include <limits>

#include "planner/distance_field.hpp"
#include "planner/wall_clock.hpp"

namespace ugvmav::planner {

TeamManager::TeamManager(std::unique_ptr<TeamMap> map, const std::vector<int>& partners)
    : last_partner_(partners) {
  Team first;
  first.map = std::move(map);
  for (std::size_t i = 0; i < partners.size(); ++i) first.members.push_back(static_cast<int>(i));
  team_of_.assign(partners.size(), 0);
  teams_.push_back(std::move(first));
}

std::vector<int> TeamManager::teamIds() const {
  std::vector<int> ids;
  for (std::size_t i = 0; i < team_of_.size(); ++i)
    ids.push_back(teams_[static_cast<std::size_t>(team_of_[i])].id);
  return ids;
}

std::vector<const TeamMap*> TeamManager::maps() const {
  std::vector<const TeamMap*> maps;
  for (const Team& team : teams_) maps.push_back(team.map.get());
  return maps;
}

const TeamMap& TeamManager::map() const {
  if (teams_.size() == 1) return *teams_.front().map;
  merged_ = std::make_unique<TeamMap>(*teams_.front().map);
  for (std::size_t t = 1; t < teams_.size(); ++t) merged_->mergeFrom(*teams_[t].map);
  return *merged_;
}

bool TeamManager::allDone() const {
  return std::all_of(teams_.begin(), teams_.end(), [](const Team& t) { return t.done; });
}

FrontierSet TeamManager::lastFrontiers() const {
  if (teams_.size() == 1) return teams_.front().last_frontiers;
  FrontierSet all;
  for (const Team& team : teams_) {
    const FrontierSet& f = team.last_frontiers;
    all.ugv.insert(all.ugv.end(), f.ugv.begin(), f.ugv.end());
    all.passive_mav.insert(all.passive_mav.end(), f.passive_mav.begin(), f.passive_mav.end());
    all.mav.insert(all.mav.end(), f.mav.begin(), f.mav.end());
    all.unreachable_targets.insert(all.unreachable_targets.end(), f.unreachable_targets.begin(),
                                   f.unreachable_targets.end());
    all.unreachable += f.unreachable;
  }
  return all;
}

void TeamManager::rememberPartners(const robots::Fleet& fleet) {
  const auto& agents = fleet.agents();
  for (std::size_t i = 0; i < agents.size(); ++i) {
    if (agents[i]->mav && agents[i]->partner >= 0) last_partner_[i] = agents[i]->partner;
  }
}

double TeamManager::takePartitioningMs() {
  const double ms = partitioning_ms_;
  partitioning_ms_ = 0.0;
  return ms;
}

std::vector<int> TeamManager::ugvsOf(const Team& team, const robots::Fleet& fleet) const {
  std::vector<int> ugvs;
  for (const int i : team.members) {
    if (fleet.agents()[static_cast<std::size_t>(i)]->ugv) ugvs.push_back(i);
  }
  return ugvs;
}

UgvGraph TeamManager::teamGraph(Team& team, const std::vector<int>& ugvs,
                                const robots::Fleet& fleet, const TeamParams& params,
                                double planning_resolution) const {
  std::vector<Eigen::Vector2d> positions;
  for (const int i : ugvs)
    positions.push_back(fleet.agents()[static_cast<std::size_t>(i)]->pose().translation().head<2>());
  const PlanningGrid space =
      coarsen(team.map->grid(), team.map->ugvTraversable(), planning_resolution);
  return ugvGraph(team.map->grid(), space, positions, params.max_ugv_distance);
}

bool TeamManager::meet(std::size_t a, std::size_t b, const robots::Fleet& fleet,
                       const TeamParams& params, double planning_resolution) {
  const auto& agents = fleet.agents();
  const double range = params.comm_range;
  const std::vector<int> first = ugvsOf(teams_[a], fleet), second = ugvsOf(teams_[b], fleet);
  // d_ij is never shorter than the straight line: only pairs within range on the floor need the
  // maps (either team's map showing them in range is enough).
  for (const int i : first) {
    for (const int j : second) {
      if ((agents[static_cast<std::size_t>(i)]->pose().translation() -
           agents[static_cast<std::size_t>(j)]->pose().translation())
              .head<2>()
              .norm() > range)
        continue;
      for (Team* team : {&teams_[a], &teams_[b]}) {
        if (teamGraph(*team, {i, j}, fleet, params, planning_resolution).distance[0][1] <= range)
          return true;
      }
    }
  }
  return false;
}

void TeamManager::reorganize(const robots::Fleet& fleet, const TeamParams& params,
                             double planning_resolution,
                             const std::function<bool(const Team&)>& due) {
  const auto start = WallClock::now();
  // Teams that meet merge, one pair at a time, until no two teams meet.
  for (bool merged = params.merge_on_meet; merged;) {
    merged = false;
    for (std::size_t a = 0; a < teams_.size() && !merged; ++a) {
      for (std::size_t b = a + 1; b < teams_.size() && !merged; ++b) {
        merged = meet(a, b, fleet, params, planning_resolution);
        if (merged) merge(a, b, fleet.time());
      }
    }
  }
  // Due teams whose UGVs dispersed split (the new teams are due as well).
  const std::size_t before = teams_.size();
  for (std::size_t t = 0; t < before; ++t) {
    if (due(teams_[t])) maybeSplit(t, fleet, params, planning_resolution);
  }
  partitioning_ms_ += millisecondsSince(start);
}

void TeamManager::merge(std::size_t a, std::size_t b, double time) {
  Team& kept = teams_[a];
  Team& gone = teams_[b];
  TeamEvent event;
  event.time = time;
  event.kind = "merge";
  event.teams = {kept.id, gone.id};
  kept.map->mergeFrom(*gone.map);
  kept.members.insert(kept.members.end(), gone.members.begin(), gone.members.end());
  std::sort(kept.members.begin(), kept.members.end());
  // Cool-downs both inherited from the team they split from are kept once.
  for (const Cooldown& theirs : gone.cooldowns) {
    const bool known =
        std::any_of(kept.cooldowns.begin(), kept.cooldowns.end(), [&](const Cooldown& c) {
          return c.kind == theirs.kind && c.position == theirs.position && c.until == theirs.until;
        });
    if (!known) kept.cooldowns.push_back(theirs);
  }
  kept.id = std::min(kept.id, gone.id);
  kept.done = false;
  kept.someone_freed = true;
  kept.next_plan_time = std::max(kept.next_plan_time, gone.next_plan_time);
  event.members = {kept.members};
  teams_.erase(teams_.begin() + static_cast<std::ptrdiff_t>(b));
  reindex();
  events_.push_back(event);
  ++merge_events_;
}

bool TeamManager::maybeSplit(std::size_t index, const robots::Fleet& fleet,
                             const TeamParams& params, double planning_resolution) {
  const std::vector<int> ugvs = ugvsOf(teams_[index], fleet);
  teams_[index].spread = 0.0;
  if (ugvs.size() < 2) return false;
  const UgvGraph graph = teamGraph(teams_[index], ugvs, fleet, params, planning_resolution);
  teams_[index].spread = graph.spread();
  if (graph.spread() <= params.partition_threshold) return false;
  const TeamPartition partition = splitTeams(graph, params.comm_range);
  if (partition.teams < 2) return false;
  split(index, ugvs, graph, partition, partsOf(teams_[index], ugvs, partition, fleet),
        fleet.time());
  return true;
}

std::vector<int> TeamManager::partsOf(const Team& team, const std::vector<int>& ugvs,
                                      const TeamPartition& partition,
                                      const robots::Fleet& fleet) const {
  const auto& agents = fleet.agents();
  std::vector<int> part_of(agents.size(), -1);
  for (std::size_t u = 0; u < ugvs.size(); ++u)
    part_of[static_cast<std::size_t>(ugvs[u])] = partition.team[u];
  for (const int i : team.members) {
    const std::size_t m = static_cast<std::size_t>(i);
    if (!agents[m]->mav) continue;
    const int partner = agents[m]->partner >= 0 ? agents[m]->partner : last_partner_[m];
    if (partner >= 0 && part_of[static_cast<std::size_t>(partner)] >= 0) {
      part_of[m] = part_of[static_cast<std::size_t>(partner)];
      continue;
    }
    // No partner in the team: the part of the nearest UGV (the first UGV's if none is finite).
    part_of[m] = part_of[static_cast<std::size_t>(ugvs.front())];
    double best = std::numeric_limits<double>::infinity();
    for (const int u : ugvs) {
      const double d = (agents[m]->pose().translation() -
                        agents[static_cast<std::size_t>(u)]->pose().translation())
                           .head<2>()
                           .norm();
      if (d < best) {
        best = d;
        part_of[m] = part_of[static_cast<std::size_t>(u)];
      }
    }
  }
  return part_of;
}

void TeamManager::split(std::size_t index, const std::vector<int>& ugvs, const UgvGraph& graph,
                        const TeamPartition& partition, const std::vector<int>& part_of,
                        double time) {
  Team& old = teams_[index];
  std::vector<Team> parts_made(static_cast<std::size_t>(partition.teams));
  for (Team& made : parts_made) {
    made.id = next_team_id_++;
    made.map = std::make_unique<TeamMap>(*old.map);  // from now on its own copy
    made.cooldowns = old.cooldowns;
    made.next_plan_time = old.next_plan_time;
    made.last_iteration_time = old.last_iteration_time;
    made.someone_freed = true;
  }
  for (const int i : old.members)
    parts_made[static_cast<std::size_t>(part_of[static_cast<std::size_t>(i)])].members.push_back(i);
  // Each part's D from the graph already made (same map, same positions).
  for (std::size_t u = 0; u < ugvs.size(); ++u) {
    for (std::size_t v = u + 1; v < ugvs.size(); ++v) {
      if (partition.team[u] == partition.team[v])
        parts_made[static_cast<std::size_t>(partition.team[u])].spread += graph.distance[u][v];
    }
  }
  teams_[index] = std::move(parts_made.front());
  for (std::size_t p = 1; p < parts_made.size(); ++p) teams_.push_back(std::move(parts_made[p]));
  reindex();
  TeamEvent event;
  event.time = time;
  event.kind = "split";
  event.spread = graph.spread();
  event.cut = partition.cut;
  event.metis_cut = partition.metis_cut;
  event.metis_worse = partition.metis_worse;
  event.from_components = partition.from_components;
  for (std::size_t p = 0; p < parts_made.size(); ++p) {
    const Team& made = teams_[p == 0 ? index : teams_.size() - parts_made.size() + p];
    event.teams.push_back(made.id);
    event.members.push_back(made.members);
  }
  events_.push_back(event);
  ++partition_events_;
}

void TeamManager::reindex() {
  for (std::size_t t = 0; t < teams_.size(); ++t) {
    for (const int i : teams_[t].members) team_of_[static_cast<std::size_t>(i)] = static_cast<int>(t);
  }
}

}  // namespace ugvmav::planner
