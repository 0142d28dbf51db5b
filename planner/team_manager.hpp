// The exploration loop's teams (one of every agent when centralized; the paper's Section IV in
// distributed mode): each team's agents, its own copy of the maps and its planning state; teams
// whose UGVs can talk merge, a team whose UGVs dispersed splits (planner/teams.* has the graph
// and the partition these decisions use), and every split and merge is recorded as a TeamEvent.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "planner/mapping.hpp"
#include "planner/task.hpp"
#include "planner/teams.hpp"
#include "robots/fleet.hpp"

namespace ugvmav::planner {

/// A change of teams in distributed mode: a split (kind "split": the teams made, their agents,
/// the spread D that set it off (m) and the partition's cut, integer weights; METIS's cut and
/// whether the exhaustive optimum beat it) or a merge (kind "merge": the two team ids, the merged
/// team's agents). Time in s.
struct TeamEvent {
  double time = 0.0;
  std::string kind;
  std::vector<int> teams;
  std::vector<std::vector<int>> members;  ///< fleet indices per team (after the event)
  double spread = 0.0;
  std::int64_t cut = -1, metis_cut = -1;
  bool metis_worse = false;
  bool from_components = false;  ///< the cut separated UGVs that can talk: the components kept
};

/// A team: its agents, its own map and planning state. Times in s of simulation.
struct Team {
  int id = 0;                ///< stable: 0 for the first, a new one per team a split makes
  std::vector<int> members;  ///< fleet indices, scene order
  std::unique_ptr<TeamMap> map;
  std::vector<Cooldown> cooldowns;  ///< the targets it leaves out for a while
  FrontierSet last_frontiers;       ///< the candidates of its last iteration
  bool done = false;                ///< its last iteration found nothing left (nothingLeft)
  /// s of simulation since which its iterations found no reachable candidate, -1 while they do
  double nothing_reachable_since = -1.0;
  double next_plan_time = 0.5;      ///< its next iteration not before (the first scans first)
  double last_iteration_time = -1.0;
  bool last_held_back = false;  ///< its last iteration held a long trip back (holdBackLongTrips)
  bool someone_freed = true;    ///< an agent became free since its last iteration
  double spread = 0.0;        ///< D of its UGVs when last computed, m
};

/// The teams of one run and the bookkeeping of their splits and merges.
class TeamManager {
 public:
  /// One team (id 0) of `partners.size()` agents with this map; `partners` holds each agent's
  /// partner now (agent index, -1 none): a MAV goes with the UGV it last followed on a split.
  TeamManager(std::unique_ptr<TeamMap> map, const std::vector<int>& partners);

  /// The teams now, in the order they plan (a split appends its new teams).
  std::vector<Team>& teams() { return teams_; }
  const std::vector<Team>& teams() const { return teams_; }
  /// The team of an agent (fleet index).
  Team& teamOf(int agent) { return teams_[static_cast<std::size_t>(team_of_[agent])]; }
  const Team& teamOf(int agent) const {
    return teams_[static_cast<std::size_t>(team_of_[agent])];
  }
  /// Each agent's team id now (scene order).
  std::vector<int> teamIds() const;
  /// Every team's map, in team order.
  std::vector<const TeamMap*> maps() const;
  /// The one team's map, or all teams' maps merged (made on each call then; valid until the next
  /// call or a change of teams).
  const TeamMap& map() const;
  /// Whether every team's last iteration found no candidate.
  bool allDone() const;
  /// The candidates of every team's last iteration together (team order; ugv, passive MAV and
  /// MAV lists each appended).
  FrontierSet lastFrontiers() const;
  /// Notes each MAV's partner now (a MAV that leaves its UGV goes with it on a split).
  void rememberPartners(const robots::Fleet& fleet);

  /// Distributed mode, before the due teams plan: teams whose UGVs can talk (within
  /// params.comm_range by either team's map) merge while params.merge_on_meet, then each team
  /// `due` says is due to plan splits when its UGVs dispersed (maybeSplit). Team graphs are made
  /// over each team's map at `planning_resolution` m.
  void reorganize(const robots::Fleet& fleet, const TeamParams& params, double planning_resolution,
                  const std::function<bool(const Team&)>& due);
  /// Splits `teams_[index]` when its UGVs dispersed (D over params.partition_threshold, 2+
  /// communication components); true when it did. Sets the team's spread either way.
  bool maybeSplit(std::size_t index, const robots::Fleet& fleet, const TeamParams& params,
                  double planning_resolution);

  /// Merges team `b` into team `a` (a < b) at `time` (s): a's map merges b's, a gets b's agents
  /// (sorted) and the cool-downs it lacks, the lower id and the later next_plan_time; b goes.
  void merge(std::size_t a, std::size_t b, double time);
  /// Splits team `index` at `time` (s) by `partition` of its UGVs `ugvs` (fleet indices, as the
  /// rows of `graph`): `part_of` gives every agent of the team its part. The first part takes
  /// the team's place, the others are appended; each gets a new id, a copy of the map and the
  /// cool-downs, and its UGVs' D from `graph`.
  void split(std::size_t index, const std::vector<int>& ugvs, const UgvGraph& graph,
             const TeamPartition& partition, const std::vector<int>& part_of, double time);

  /// Splits and merges so far, and every one of them in the order they happened.
  int partitionEvents() const { return partition_events_; }
  int mergeEvents() const { return merge_events_; }
  const std::vector<TeamEvent>& events() const { return events_; }
  /// Wall-clock time spent reorganizing since the last call, ms.
  double takePartitioningMs();

 private:
  /// A team's UGVs (fleet indices, scene order).
  std::vector<int> ugvsOf(const Team& team, const robots::Fleet& fleet) const;
  /// The UGV graph of these UGVs over the team's own map.
  UgvGraph teamGraph(Team& team, const std::vector<int>& ugvs, const robots::Fleet& fleet,
                     const TeamParams& params, double planning_resolution) const;
  /// Whether two UGVs of teams a and b are within comm_range by either team's map.
  bool meet(std::size_t a, std::size_t b, const robots::Fleet& fleet, const TeamParams& params,
            double planning_resolution);
  /// Each agent's part: a UGV's from the partition; a MAV goes with the UGV it follows or last
  /// followed, else with the nearest UGV.
  std::vector<int> partsOf(const Team& team, const std::vector<int>& ugvs,
                           const TeamPartition& partition, const robots::Fleet& fleet) const;
  void reindex();

  std::vector<Team> teams_;
  std::vector<int> team_of_;       ///< agent -> index into teams_
  std::vector<int> last_partner_;  ///< MAV -> the UGV it last followed (its team on a split)
  int next_team_id_ = 1, partition_events_ = 0, merge_events_ = 0;
  double partitioning_ms_ = 0.0;  ///< team bookkeeping since the last takePartitioningMs
  std::vector<TeamEvent> events_;
  mutable std::unique_ptr<TeamMap> merged_;
};

}  // namespace ugvmav::planner
