#include "tools/cli/instance_json.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "tools/cli/cli_common.hpp"

namespace ugvmav::tools {
namespace {

using nlohmann::json;

// Reads a JSON value at a key path, with messages naming the file and the path.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw InputError(fmt::format("{}: {}: {}", file_, path, message));
  }
  const json& member(const json& object, const std::string& path, const char* key,
                     bool required = true) const {
    static const json kNull;
    if (!object.is_object()) fail(path, "must be an object");
    const auto found = object.find(key);
    if (found == object.end()) {
      if (required) fail(path.empty() ? key : path + "." + key, "missing");
      return kNull;
    }
    return *found;
  }
  double number(const json& value, const std::string& path, double low, double high) const {
    if (!value.is_number()) fail(path, "must be a number");
    const double result = value.get<double>();
    if (!std::isfinite(result) || result < low || result > high)
      fail(path, fmt::format("must lie in [{}, {}] ({})", low, high, result));
    return result;
  }
  // A distance: a number >= 0, or null (unreachable).
  double distance(const json& value, const std::string& path) const {
    if (value.is_null()) return planner::AllocationInstance::kUnreachable;
    return number(value, path, 0.0, 1e9);
  }
  int index(const json& value, const std::string& path, int size) const {
    if (!value.is_number_integer()) fail(path, "must be an integer index");
    const long long result = value.get<long long>();
    if (result < 0 || result >= size)
      fail(path, fmt::format("index {} out of range [0, {})", result, size));
    return static_cast<int>(result);
  }
  const json& array(const json& value, const std::string& path, std::size_t size = 0) const {
    if (!value.is_array()) fail(path, "must be an array");
    if (size != 0 && value.size() != size)
      fail(path, fmt::format("must have {} entries ({})", size, value.size()));
    return value;
  }
  void onlyKeys(const json& object, const std::string& path,
                const std::vector<std::string>& keys) const {
    if (!object.is_object()) fail(path.empty() ? "(top level)" : path, "must be an object");
    for (auto it = object.begin(); it != object.end(); ++it) {
      if (std::find(keys.begin(), keys.end(), it.key()) == keys.end()) {
        std::string known;
        for (const auto& key : keys) known += (known.empty() ? "" : ", ") + key;
        fail(path.empty() ? it.key() : path + "." + it.key(), "unknown key (known: " + known + ")");
      }
    }
  }

 private:
  std::string file_;
};

planner::AllocationInstance instanceFrom(const json& document, const Reader& reader,
                                         const std::string& file);

}  // namespace

planner::AllocationInstance readInstance(const std::string& file) {
  std::ifstream stream(file, std::ios::binary);
  if (!stream) throw InputError(file + ": cannot read the file");
  std::stringstream buffer;
  buffer << stream.rdbuf();
  const std::string text = buffer.str();
  json document;
  try {
    document = json::parse(text);
  } catch (const json::parse_error& error) {
    const std::size_t offset = std::min<std::size_t>(error.byte, text.size());
    const long line =
        1 + std::count(text.begin(), text.begin() + static_cast<long>(offset == 0 ? 0 : offset - 1),
                       '\n');
    std::string what = error.what();
    const std::size_t colon = what.find("; ");
    if (colon != std::string::npos) what = what.substr(colon + 2);
    throw InputError(fmt::format("{}:{}: not valid JSON: {}", file, line, what));
  }
  try {
    return instanceFrom(document, Reader(file), file);
  } catch (const json::exception& error) {
    // Every shape is checked before it is used; this is the net under a check that was missed.
    throw InputError(fmt::format("{}: not a valid instance: {}", file, error.what()));
  }
}

namespace {

// The instance's "agents" entries.
std::vector<planner::AllocationAgent> agentsFrom(const json& document, const Reader& reader) {
  std::vector<planner::AllocationAgent> result;
  const json& agents = reader.array(reader.member(document, "", "agents"), "agents");
  for (std::size_t a = 0; a < agents.size(); ++a) {
    const std::string path = fmt::format("agents[{}]", a);
    reader.onlyKeys(agents[a], path, {"name", "role", "position", "partner", "continuation"});
    planner::AllocationAgent agent;
    const json& name = reader.member(agents[a], path, "name");
    if (!name.is_string() || name.get<std::string>().empty())
      reader.fail(path + ".name", "must be a non-empty string");
    agent.name = name.get<std::string>();
    const json& role = reader.member(agents[a], path, "role");
    const std::string role_text = role.is_string() ? role.get<std::string>() : "";
    if (role_text == "ugv")
      agent.role = planner::AgentRole::Ugv;
    else if (role_text == "active_mav")
      agent.role = planner::AgentRole::ActiveMav;
    else if (role_text == "passive_mav")
      agent.role = planner::AgentRole::PassiveMav;
    else
      reader.fail(path + ".role", "must be ugv, active_mav or passive_mav");
    const json& position =
        reader.array(reader.member(agents[a], path, "position"), path + ".position", 2);
    agent.position = {reader.number(position[0], path + ".position[0]", -1e6, 1e6),
                      reader.number(position[1], path + ".position[1]", -1e6, 1e6)};
    const json& partner = reader.member(agents[a], path, "partner", false);
    if (!partner.is_null())
      agent.partner = reader.index(partner, path + ".partner", static_cast<int>(agents.size()));
    const json& continuation = reader.member(agents[a], path, "continuation", false);
    if (!continuation.is_null()) {
      const json& point = reader.array(continuation, path + ".continuation", 2);
      agent.continuation =
          Eigen::Vector2d(reader.number(point[0], path + ".continuation[0]", -1e6, 1e6),
                          reader.number(point[1], path + ".continuation[1]", -1e6, 1e6));
    }
    result.push_back(agent);
  }
  return result;
}

// The instance's "targets" entries.
std::vector<planner::AllocationTarget> targetsFrom(const json& document, const Reader& reader) {
  std::vector<planner::AllocationTarget> result;
  const json& targets = reader.array(reader.member(document, "", "targets"), "targets");
  for (std::size_t j = 0; j < targets.size(); ++j) {
    const std::string path = fmt::format("targets[{}]", j);
    reader.onlyKeys(targets[j], path, {"kind", "position", "gain"});
    planner::AllocationTarget target;
    const json& kind = reader.member(targets[j], path, "kind");
    const std::string kind_text = kind.is_string() ? kind.get<std::string>() : "";
    if (kind_text != "ugv" && kind_text != "mav") reader.fail(path + ".kind", "must be ugv or mav");
    target.mav = kind_text == "mav";
    const json& position =
        reader.array(reader.member(targets[j], path, "position"), path + ".position", 2);
    target.position = {reader.number(position[0], path + ".position[0]", -1e6, 1e6),
                       reader.number(position[1], path + ".position[1]", -1e6, 1e6)};
    target.gain = reader.number(reader.member(targets[j], path, "gain"), path + ".gain", 0.0, 1e9);
    result.push_back(target);
  }
  return result;
}

planner::AllocationInstance instanceFrom(const json& document, const Reader& reader,
                                         const std::string& file) {
  if (!document.is_object()) reader.fail("(top level)", "must be an object");
  reader.onlyKeys(
      document, "",
      {"agents", "targets", "distance", "agent_distance", "ff", "cf", "min_distance_ugv",
       "min_distance_mav", "distance_floor", "join_gain", "constraints"});
  planner::AllocationInstance instance;
  instance.agents = agentsFrom(document, reader);
  instance.targets = targetsFrom(document, reader);
  const int n = static_cast<int>(instance.agents.size());
  const int t = static_cast<int>(instance.targets.size());
  const json& distance = reader.array(reader.member(document, "", "distance"), "distance");
  if (static_cast<int>(distance.size()) != n)
    reader.fail("distance", fmt::format("must have one row per agent ({} rows, {} agents)",
                                        distance.size(), n));
  for (int a = 0; a < n; ++a) {
    const std::string path = fmt::format("distance[{}]", a);
    const json& row = reader.array(distance[static_cast<std::size_t>(a)], path);
    if (static_cast<int>(row.size()) != t)
      reader.fail(path, fmt::format("must have one value per target ({} values, {} targets)",
                                    row.size(), t));
    std::vector<double> values;
    for (int j = 0; j < t; ++j)
      values.push_back(
          reader.distance(row[static_cast<std::size_t>(j)], fmt::format("{}[{}]", path, j)));
    instance.distance.push_back(values);
  }
  instance.agent_distance.assign(
      static_cast<std::size_t>(n),
      std::vector<double>(static_cast<std::size_t>(n), planner::AllocationInstance::kUnreachable));
  const json& agent_distance = reader.member(document, "", "agent_distance", false);
  if (!agent_distance.is_null()) {
    reader.array(agent_distance, "agent_distance", 0);
    if (static_cast<int>(agent_distance.size()) != n)
      reader.fail("agent_distance", fmt::format("must have one row per agent ({} rows, {} agents)",
                                                agent_distance.size(), n));
    for (int a = 0; a < n; ++a) {
      const std::string path = fmt::format("agent_distance[{}]", a);
      const json& row = reader.array(agent_distance[static_cast<std::size_t>(a)], path);
      if (static_cast<int>(row.size()) != n)
        reader.fail(path, fmt::format("must have one value per agent ({} values, {} agents)",
                                      row.size(), n));
      for (int b = 0; b < n; ++b)
        instance.agent_distance[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)] =
            reader.distance(row[static_cast<std::size_t>(b)], fmt::format("{}[{}]", path, b));
    }
  }
  for (const char* key : {"ff", "cf"}) {
    const json& pairs = reader.member(document, "", key, false);
    if (pairs.is_null()) continue;
    reader.array(pairs, key);
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const std::string path = fmt::format("{}[{}]", key, k);
      const json& pair = reader.array(pairs[k], path, 2);
      const bool ff = std::string(key) == "ff";
      const int first = reader.index(pair[0], path + "[0]", ff ? t : n);
      const int second = reader.index(pair[1], path + "[1]", t);
      (ff ? instance.ff : instance.cf).emplace_back(first, second);
    }
  }
  auto optional = [&](const char* key, double fallback, double low, double high) {
    const json& value = reader.member(document, "", key, false);
    return value.is_null() ? fallback : reader.number(value, key, low, high);
  };
  instance.min_distance_ugv = optional("min_distance_ugv", instance.min_distance_ugv, 0.0, 1e3);
  instance.min_distance_mav = optional("min_distance_mav", instance.min_distance_mav, 0.0, 1e3);
  instance.distance_floor = optional("distance_floor", instance.distance_floor, 1e-6, 1e3);
  instance.join_gain = optional("join_gain", instance.join_gain, 1e-9, 1e3);
  const json& constraints = reader.member(document, "", "constraints", false);
  if (!constraints.is_null()) {
    const std::string text = constraints.is_string() ? constraints.get<std::string>() : "";
    if (text != "full" && text != "relaxed") reader.fail("constraints", "must be full or relaxed");
    instance.relaxed = text == "relaxed";
  }
  try {
    instance.validate();
  } catch (const std::invalid_argument& error) {
    throw InputError(fmt::format("{}: {}", file, error.what()));
  }
  return instance;
}

}  // namespace

nlohmann::json instanceJson(const planner::AllocationInstance& instance) {
  json agents = json::array(), targets = json::array();
  for (const auto& agent : instance.agents) {
    json entry = {{"name", agent.name},
                  {"role", planner::toString(agent.role)},
                  {"position", {agent.position.x(), agent.position.y()}}};
    entry["partner"] = agent.partner >= 0 ? json(agent.partner) : json(nullptr);
    if (agent.continuation)
      entry["continuation"] = {agent.continuation->x(), agent.continuation->y()};
    agents.push_back(entry);
  }
  for (const auto& target : instance.targets) {
    targets.push_back({{"kind", target.mav ? "mav" : "ugv"},
                       {"position", {target.position.x(), target.position.y()}},
                       {"gain", target.gain}});
  }
  auto matrix = [](const std::vector<std::vector<double>>& values) {
    json rows = json::array();
    for (const auto& row : values) {
      json out = json::array();
      for (const double value : row)
        out.push_back(std::isfinite(value) ? json(value) : json(nullptr));
      rows.push_back(out);
    }
    return rows;
  };
  json ff = json::array(), cf = json::array();
  for (const auto& [g, q] : instance.ff) ff.push_back({g, q});
  for (const auto& [u, q] : instance.cf) cf.push_back({u, q});
  return {{"agents", agents},
          {"targets", targets},
          {"distance", matrix(instance.distance)},
          {"agent_distance", matrix(instance.agent_distance)},
          {"ff", ff},
          {"cf", cf},
          {"min_distance_ugv", instance.min_distance_ugv},
          {"min_distance_mav", instance.min_distance_mav},
          {"distance_floor", instance.distance_floor},
          {"join_gain", instance.join_gain},
          {"constraints", instance.relaxed ? "relaxed" : "full"}};
}

nlohmann::json allocationJson(const planner::AllocationInstance& instance,
                              const planner::Allocation& allocation) {
  json assignment = json::array();
  for (std::size_t a = 0; a < instance.agents.size(); ++a) {
    const int target = allocation.target[a];
    const int helper = allocation.helper[a];
    const planner::AgentRole role = instance.agents[a].role;
    std::string action = target >= 0 ? "goto" : "stay";
    if (role == planner::AgentRole::ActiveMav && helper >= 0) action = "become_passive";
    if (role == planner::AgentRole::PassiveMav && helper >= 0) action = "become_active";
    json entry = {{"agent", instance.agents[a].name}, {"action", action}};
    entry["target"] = target >= 0 ? json(target) : json(nullptr);
    entry["helper"] =
        helper >= 0 ? json(instance.agents[static_cast<std::size_t>(helper)].name) : json(nullptr);
    // The routes allocator: the whole route (its first target is `target`).
    if (!allocation.route.empty() && target >= 0) entry["route"] = allocation.route[a];
    assignment.push_back(entry);
  }
  return {{"objective", planner::objective(instance, allocation)},
          {"assignment", assignment},
          {"solve_ms", allocation.solve_ms},
          {"status", allocation.status},
          {"nodes", allocation.nodes}};
}

}  // namespace ugvmav::tools
