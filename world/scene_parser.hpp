// Internal to world/ (included only by the scene's own .cpp files): the scene file parser, its
// helpers and the `--set` override applier. scene_parser.cpp holds the parser's core (fields,
// values, settings, overrides), scene_sections.cpp the world:, objects: and robots: sections and
// the placement checks; world/scene.hpp is the public interface.
#pragma once

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "world/geometry.hpp"
#include "world/map_image.hpp"
#include "world/numeric.hpp"
#include "world/scene.hpp"

namespace ugvmav::world::scene_parsing {

inline constexpr double kYawTolerance = 1e-12;  // rad, for comparing yaws after a degree round trip

inline double degreesToRadians(double degrees) { return degrees * kPi / 180.0; }
inline double radiansToDegrees(double radians) { return radians * 180.0 / kPi; }

inline int lineOf(const YAML::Node& node) {
  return node.Mark().line >= 0 ? node.Mark().line + 1 : 1;
}

// How a node looks in an error message.
inline std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "empty";
  if (node.IsScalar()) return node.Scalar();
  YAML::Emitter emitter;
  emitter << YAML::Flow << node;
  std::string text = emitter.c_str();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

// True when `word` is not empty and every character is a lower-case letter, a digit, an
// underscore or (with `upper_case`) an upper-case letter.
inline bool isIdentifier(const std::string& word, bool upper_case) {
  if (word.empty()) return false;
  return std::all_of(word.begin(), word.end(), [&](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
           (upper_case && c >= 'A' && c <= 'Z');
  });
}

// A key of a mapping with its value and the key's line.
struct Field {
  YAML::Node value;
  int line = 1;
  std::string path;  // e.g. "robots[2].pose"
};

using Fields = std::map<std::string, Field>;

// True when `part` is a non-empty word of letters, digits, '_' and '-' (a key of a --set path).
inline bool isKeyWord(const std::string& part) {
  return !part.empty() && std::all_of(part.begin(), part.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

// Splits a dotted key path; empty when it is not words joined by single dots.
inline std::vector<std::string> keyPath(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = key.find('.', start);
    parts.push_back(key.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (!isKeyWord(parts.back())) return {};
    if (end == std::string::npos) return parts;
    start = end + 1;
  }
}

// Applies `--set` overrides to a parsed scene document. Each override's nodes are loaded with
// line numbers from `first_line` on, past the file's own, so that problems found in them can be
// told apart from the file's.
class OverrideApplier {
 public:
  explicit OverrideApplier(int first_line) : next_line_(first_line) {}

  // Applies `override_` to the mapping `root`; returns a problem, or "" when it applied.
  std::string apply(YAML::Node& root, const SceneOverride& override_) {
    OverrideLines lines;
    lines.first_line = next_line_;
    lines.last_line = next_line_ + static_cast<int>(std::count(override_.value.begin(),
                                                               override_.value.end(), '\n'));
    lines.option = override_.option();
    next_line_ = lines.last_line + 1;
    override_lines_.push_back(lines);
    const int line = lines.first_line;

    const std::vector<std::string> parts = keyPath(override_.key);
    if (parts.empty()) {
      return fmt::format("the key must be words of letters, digits, '_' or '-' joined by dots ({})",
                         override_.key);
    }
    YAML::Node value;
    try {
      value.reset(load(line, override_.value));
      if (value.Mark().line < 0) value.reset(load(line, "~"));  // empty text: null, with its line
    } catch (const YAML::ParserException& exception) {
      return "the value is not valid YAML: " + exception.msg;
    }
    std::vector<std::string> path = parts;
    robotsInMappingForm(root, path, value);
    YAML::Node result;
    const std::string problem = withValue(root, override_.key, path, 0, value, line, result);
    if (problem.empty()) root.reset(result);
    return problem;
  }

  const std::vector<OverrideLines>& overrideLines() const { return override_lines_; }

 private:
  // `robots:` as a list is short for {fleet: LIST}: a key below `robots` turns a list into that
  // mapping (in a copy of `root`), and a list set for `robots` when it is a mapping sets its
  // list (`path` becomes robots.fleet), so that the fleet settings stay.
  static void robotsInMappingForm(YAML::Node& root, std::vector<std::string>& path,
                                  const YAML::Node& value) {
    if (path[0] != "robots" || !root.IsMap()) return;
    auto isRobots = [](const YAML::Node& key) {
      return key.IsScalar() && key.Scalar() == "robots";
    };
    YAML::Node robots, robots_key;
    for (const auto& entry : root) {
      if (!isRobots(entry.first)) continue;
      robots_key.reset(entry.first);
      robots.reset(entry.second);
      break;
    }
    if (!robots.IsDefined()) return;
    if (path.size() == 1 && value.IsSequence() && robots.IsMap()) {
      path.push_back(kRobotListKey);
    } else if (path.size() > 1 && robots.IsSequence()) {
      YAML::Node mapping(YAML::NodeType::Map);
      mapping.force_insert(load(lineOf(robots_key), kRobotListKey), robots);
      YAML::Node copy(YAML::NodeType::Map);
      bool replaced = false;
      for (const auto& entry : root) {
        const bool first = !replaced && isRobots(entry.first);
        replaced = replaced || first;
        copy.force_insert(entry.first, first ? mapping : entry.second);
      }
      root.reset(copy);
    }
  }

  // A copy of the mapping (or null) `map` with parts[index...] set to `value` into `result`, or a
  // problem. Only the mappings along the path are new; every other node is shared, never changed,
  // so that nodes the file shares through YAML aliases keep their values elsewhere.
  static std::string withValue(const YAML::Node& map, const std::string& key,
                               const std::vector<std::string>& parts, std::size_t index,
                               const YAML::Node& value, int line, YAML::Node& result) {
    const std::string& part = parts[index];
    const bool last = index + 1 == parts.size();
    std::string path;
    for (std::size_t i = 0; i <= index; ++i) path += (i == 0 ? "" : ".") + parts[i];
    // The value for the key: `value` at the end of the path, else the mapping below, updated.
    auto below = [&](const YAML::Node& existing, YAML::Node& updated) -> std::string {
      if (last) {
        updated.reset(value);
        return "";
      }
      if (existing.IsSequence()) {
        return fmt::format(
            "cannot set '{}': '{}' is a list, not a mapping (--set reaches mapping keys only)", key,
            path);
      }
      if (existing.IsDefined() && !existing.IsNull() && !existing.IsMap()) {
        return fmt::format("cannot set '{}': '{}' is a single value ({}), not a mapping", key, path,
                           describe(existing));
      }
      return withValue(existing, key, parts, index + 1, value, line, updated);
    };
    YAML::Node copy(YAML::NodeType::Map);
    bool found = false;
    if (map.IsMap()) {
      for (const auto& entry : map) {
        if (found || !entry.first.IsScalar() || entry.first.Scalar() != part) {
          copy.force_insert(entry.first, entry.second);
          continue;
        }
        found = true;
        YAML::Node updated;
        const std::string problem = below(entry.second, updated);
        if (!problem.empty()) return problem;
        // A replaced value gets the override's key, so that the key's line is the override's.
        copy.force_insert(last ? load(line, "'" + part + "'") : entry.first, updated);
      }
    }
    if (!found) {
      YAML::Node updated;
      const std::string problem = below(YAML::Node(YAML::NodeType::Null), updated);
      if (!problem.empty()) return problem;
      copy.force_insert(load(line, "'" + part + "'"), updated);
    }
    result.reset(copy);
    return "";
  }

  // `text` parsed as YAML, its first line numbered `line`.
  static YAML::Node load(int line, const std::string& text) {
    return YAML::Load(std::string(static_cast<std::size_t>(line - 1), '\n') + text);
  }

  int next_line_;
  std::vector<OverrideLines> override_lines_;
};

// Collects every problem of one scene file, then throws them sorted: unknown keys first.
class Parser {
 public:
  Parser(std::string file, std::filesystem::path base_directory)
      : file_(std::move(file)), base_directory_(std::move(base_directory)) {}

  Scene parse(const std::string& text, const std::vector<SceneOverride>& overrides);

 private:
  void unknown(int line, const std::string& message) { unknown_.push_back({file_, line, message}); }
  void error(int line, const std::string& message) { errors_.push_back({file_, line, message}); }
  // How a message refers to another place of the scene: "line N", or the override holding it.
  std::string lineName(int line) const {
    const SceneDiagnostic located = locate(file_, override_lines_, line, "");
    return located.line > 0 ? fmt::format("line {}", line) : located.file;
  }

  Fields fields(const YAML::Node& map, const std::string& path,
                const std::vector<std::string>& known);
  bool require(const Fields& fields, const std::string& key, int line, const std::string& path);
  std::optional<double> number(const Field& field);
  std::optional<double> positive(const Field& field);
  std::optional<Eigen::Vector2d> vector2(const Field& field, bool positive_components);
  std::optional<std::string> text(const Field& field);
  std::optional<bool> boolean(const Field& field);

  void parseWorld(const Field& world_field, Scene& scene);
  Settings settings(const YAML::Node& node, int line, const std::string& path);
  void parseObjects(const Field& field, Scene& scene);
  void parseRobots(const Field& field, Scene& scene);
  void checkPlacement(const Scene& scene);
  void checkPartners(const Scene& scene, int robots_line);

  std::string file_;
  std::filesystem::path base_directory_;
  std::vector<OverrideLines> override_lines_;
  std::vector<SceneDiagnostic> unknown_;
  std::vector<SceneDiagnostic> errors_;
  bool bounds_known_ = false;      // the world extent could be determined
  std::vector<int> object_lines_;  // line of each parsed object
  std::vector<int> wall_lines_;    // line of each parsed wall
  struct RobotLines {
    int pose = 1;     // line of the pose key
    int partner = 1;  // line of the partner key, or of the robot entry without one
  };
  std::vector<RobotLines> robot_lines_;  // lines of each parsed robot
  // Name -> type word of every robot entry that has both, parsed or not, so that an error in one
  // robot does not also report its partner or the fleet as missing.
  std::map<std::string, std::string> declared_robots_;
};

}  // namespace ugvmav::world::scene_parsing
