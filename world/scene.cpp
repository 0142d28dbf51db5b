#include "world/scene.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "world/geometry.hpp"
#include "world/map_image.hpp"
#include "world/numeric.hpp"

namespace ugvmav::world {
namespace {

constexpr double kYawTolerance = 1e-12;  // rad, for comparing yaws after a degree round trip

double degreesToRadians(double degrees) { return degrees * kPi / 180.0; }
double radiansToDegrees(double radians) { return radians * 180.0 / kPi; }

int lineOf(const YAML::Node& node) { return node.Mark().line >= 0 ? node.Mark().line + 1 : 1; }

// How a node looks in an error message.
std::string describe(const YAML::Node& node) {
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
bool isIdentifier(const std::string& word, bool upper_case) {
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
bool isKeyWord(const std::string& part) {
  return !part.empty() && std::all_of(part.begin(), part.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

// Splits a dotted key path; empty when it is not words joined by single dots.
std::vector<std::string> keyPath(const std::string& key) {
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

Fields Parser::fields(const YAML::Node& map, const std::string& path,
                      const std::vector<std::string>& known) {
  Fields result;
  for (const auto& entry : map) {
    const int line = lineOf(entry.first);
    if (!entry.first.IsScalar()) {
      error(line, fmt::format("{}: keys must be plain words ({})", path.empty() ? "scene" : path,
                              describe(entry.first)));
      continue;
    }
    const std::string key = entry.first.Scalar();
    const std::string key_path = path.empty() ? key : path + "." + key;
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      unknown(line, unknownKeyMessage(path, key, known));
      continue;
    }
    if (result.count(key)) {
      error(line,
            fmt::format("duplicate key '{}' (first at {})", key_path, lineName(result[key].line)));
      continue;
    }
    result[key] = Field{entry.second, line, key_path};
  }
  return result;
}

bool Parser::require(const Fields& fields, const std::string& key, int line,
                     const std::string& path) {
  if (fields.count(key)) return true;
  error(line, fmt::format("missing required key '{}'", path.empty() ? key : path + "." + key));
  return false;
}

std::optional<double> Parser::number(const Field& field) {
  double value = 0.0;
  bool ok = field.value.IsScalar();
  if (ok) {
    try {
      value = field.value.as<double>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
  }
  if (!ok) {
    error(field.line, fmt::format("{}: must be a number ({})", field.path, describe(field.value)));
    return std::nullopt;
  }
  if (!std::isfinite(value)) {
    error(field.line, fmt::format("{}: must be finite ({})", field.path, describe(field.value)));
    return std::nullopt;
  }
  return value;
}

std::optional<double> Parser::positive(const Field& field) {
  const auto value = number(field);
  if (value && *value <= 0.0) {
    error(field.line, fmt::format("{}: must be positive ({})", field.path, describe(field.value)));
    return std::nullopt;
  }
  return value;
}

std::optional<Eigen::Vector2d> Parser::vector2(const Field& field, bool positive_components) {
  if (!field.value.IsSequence() || field.value.size() != 2) {
    error(field.line, fmt::format("{}: must be a pair [a, b] of numbers ({})", field.path,
                                  describe(field.value)));
    return std::nullopt;
  }
  Eigen::Vector2d result;
  for (int i = 0; i < 2; ++i) {
    const Field element{field.value[i], field.line, fmt::format("{}[{}]", field.path, i)};
    const auto value = positive_components ? positive(element) : number(element);
    if (!value) return std::nullopt;
    result[i] = *value;
  }
  return result;
}

std::optional<std::string> Parser::text(const Field& field) {
  if (!field.value.IsScalar() || field.value.Scalar().empty()) {
    error(field.line, fmt::format("{}: must be a word ({})", field.path, describe(field.value)));
    return std::nullopt;
  }
  return field.value.Scalar();
}

std::optional<bool> Parser::boolean(const Field& field) {
  if (field.value.IsScalar()) {
    try {
      return field.value.as<bool>();
    } catch (const YAML::Exception&) {
    }
  }
  error(field.line,
        fmt::format("{}: must be true or false ({})", field.path, describe(field.value)));
  return std::nullopt;
}

Scene Parser::parse(const std::string& text_in, const std::vector<SceneOverride>& overrides) {
  Scene scene;
  YAML::Node root;
  try {
    root = YAML::Load(text_in);
  } catch (const YAML::ParserException& exception) {
    error(exception.mark.line + 1, "YAML syntax error: " + exception.msg);
    throw SceneError(errors_);
  }
  if (!root.IsMap()) {
    error(root.IsDefined() && !root.IsNull() ? lineOf(root) : 1,
          "a scene file must be a mapping of keys (name, world, robots, ...)");
    throw SceneError(errors_);
  }
  if (!overrides.empty()) {
    OverrideApplier applier(static_cast<int>(std::count(text_in.begin(), text_in.end(), '\n')) + 2);
    for (const SceneOverride& override_ : overrides) {
      const std::string problem = applier.apply(root, override_);
      if (!problem.empty()) errors_.push_back({override_.option(), 0, problem});
    }
    if (!errors_.empty()) throw SceneError(errors_);
    override_lines_ = applier.overrideLines();
    scene.override_lines = override_lines_;
  }
  const Fields top = fields(root, "", {"name", "seed", "world", "robots", "sensors", "planner"});
  if (require(top, "name", 1, "")) {
    const Field& field = top.at("name");
    if (const auto name = text(field)) {
      if (!isIdentifier(*name, false)) {
        error(field.line, fmt::format("name: must match [a-z0-9_]+ ({})", *name));
      } else {
        scene.name = *name;
      }
    }
  }
  if (top.count("seed")) {
    const Field& field = top.at("seed");
    const std::string value = field.value.IsScalar() ? field.value.Scalar() : "";
    bool ok = !value.empty() && value.size() <= 20 &&
              std::all_of(value.begin(), value.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (ok) {
      try {
        std::size_t used = 0;
        scene.seed = std::stoull(value, &used);
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok)
      error(field.line, fmt::format("seed: must be a whole number from 0 to 2^64-1 ({})",
                                    describe(field.value)));
  }
  if (top.count("sensors")) {
    const Field& field = top.at("sensors");
    if (!field.value.IsNull() && !field.value.IsMap()) {
      error(field.line, fmt::format("sensors: must be a mapping ({})", describe(field.value)));
    } else if (field.value.IsMap()) {
      scene.sensors = settings(field.value, field.line, "sensors");
    }
  }
  if (top.count("planner")) {
    const Field& field = top.at("planner");
    if (!field.value.IsNull() && !field.value.IsMap()) {
      error(field.line, fmt::format("planner: must be a mapping ({})", describe(field.value)));
    } else if (field.value.IsMap()) {
      scene.planner = settings(field.value, field.line, "planner");
    }
  }
  if (require(top, "world", 1, "")) parseWorld(top.at("world"), scene);
  int robots_line = 1;
  if (require(top, "robots", 1, "")) {
    const Field& field = top.at("robots");
    robots_line = field.line;
    if (field.value.IsMap()) {
      // The mapping form: the robot list under `fleet`, every other key a fleet setting.
      bool has_list = false;
      for (const auto& entry : field.value) {
        if (!has_list && entry.first.IsScalar() && entry.first.Scalar() == kRobotListKey) {
          has_list = true;
          robots_line = lineOf(entry.first);
          parseRobots(Field{entry.second, robots_line, std::string("robots.") + kRobotListKey},
                      scene);
        }
      }
      // Duplicate keys (also a second list) are reported here, unknown ones by the robots layer.
      scene.robot_settings = settings(field.value, field.line, "robots");
      auto& entries = scene.robot_settings.entries;
      entries.erase(std::remove_if(entries.begin(), entries.end(),
                                   [](const auto& entry) { return entry.first == kRobotListKey; }),
                    entries.end());
      if (!has_list)
        error(field.line, fmt::format("missing required key 'robots.{}' (the robot list)",
                                      kRobotListKey));
    } else {
      parseRobots(field, scene);
    }
  }
  checkPartners(scene, robots_line);
  if (bounds_known_) checkPlacement(scene);

  if (!unknown_.empty() || !errors_.empty())
    throw SceneError(sortAndLocate(unknown_, errors_, override_lines_));
  return scene;
}

// A section kept as a tree for a higher layer; duplicate keys are reported here.
Settings Parser::settings(const YAML::Node& node, int line, const std::string& path) {
  Settings result;
  result.line = line;
  if (node.IsScalar()) {
    result.kind = Settings::Kind::Scalar;
    result.value = node.Scalar();
  } else if (node.IsMap()) {
    result.kind = Settings::Kind::Map;
    for (const auto& entry : node) {
      const int key_line = lineOf(entry.first);
      const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : describe(entry.first);
      if (result.find(key) != nullptr) {
        error(key_line, fmt::format("duplicate key '{}.{}' (first at {})", path, key,
                                    lineName(result.find(key)->line)));
        continue;
      }
      result.entries.emplace_back(key, settings(entry.second, key_line, path + "." + key));
    }
  } else {
    result.kind = Settings::Kind::Other;
    result.value = describe(node);
  }
  return result;
}

void Parser::parseWorld(const Field& world_field, Scene& scene) {
  if (!world_field.value.IsMap()) {
    error(world_field.line,
          fmt::format("world: must be a mapping ({})", describe(world_field.value)));
    return;
  }
  const Fields world =
      fields(world_field.value, "world",
             {"size", "wall_height", "wall_thickness", "walls", "map_image", "objects"});
  // Indoor walls: at most kMaxWallHeight high and kMaxWallThickness thick.
  auto bounded = [&](const char* key, double maximum, double& target) {
    if (!world.count(key)) return;
    const Field& field = world.at(key);
    const auto value = positive(field);
    if (value && *value > maximum) {
      error(field.line, fmt::format("{}: must be at most {:g} m ({})", field.path, maximum,
                                    describe(field.value)));
    } else if (value) {
      target = *value;
    }
  };
  bounded("wall_height", kMaxWallHeight, scene.wall_height);
  bounded("wall_thickness", kMaxWallThickness, scene.wall_thickness);
  const bool has_map = world.count("map_image") > 0;
  int extent_line = world_field.line;
  if (has_map) {
    const Field& field = world.at("map_image");
    extent_line = field.line;
    for (const char* conflicting : {"size", "walls"}) {
      if (world.count(conflicting)) {
        error(world.at(conflicting).line,
              fmt::format("world.{}: cannot be used with world.map_image (the map gives the walls "
                          "and extent)",
                          conflicting));
      }
    }
    if (const auto path = text(field)) {
      const std::filesystem::path resolved = std::filesystem::path(*path).is_absolute()
                                                 ? std::filesystem::path(*path)
                                                 : base_directory_ / *path;
      try {
        MapImage map = loadMapImage(resolved, *path, kMaxPlanningCells);
        scene.bounds_min = map.origin;
        scene.bounds_max = map.origin + map.resolution * Eigen::Vector2d(map.width, map.height);
        scene.map_image = std::move(map);
        bounds_known_ = true;
      } catch (const MapImageError& map_error) {
        error(field.line,
              fmt::format("world.map_image: {}: {}", map_error.where(), map_error.message()));
      }
    }
  } else if (require(world, "size", world_field.line, "world")) {
    const Field& field = world.at("size");
    extent_line = field.line;
    if (const auto size = vector2(field, true)) {
      scene.bounds_min = Eigen::Vector2d::Zero();
      scene.bounds_max = *size;
      bounds_known_ = true;
    }
  }
  if (bounds_known_) {
    const Eigen::Vector2d size = scene.size();
    const double cells =
        std::ceil(size.x() / kPlanningCellSize) * std::ceil(size.y() / kPlanningCellSize);
    if (cells > static_cast<double>(kMaxPlanningCells)) {
      error(extent_line,
            fmt::format("world: {:g} m x {:g} m needs {:.0f} planning cells at {} m, above the cap "
                        "of {} cells "
                        "(1 GiB at 16 bytes per cell)",
                        size.x(), size.y(), cells, kPlanningCellSize, kMaxPlanningCells));
      bounds_known_ = false;
    }
  }
  if (world.count("walls") && !has_map) {
    const Field& field = world.at("walls");
    if (!field.value.IsSequence()) {
      error(field.line,
            fmt::format("world.walls: must be a list of segments [[x1, y1], [x2, y2]] ({})",
                        describe(field.value)));
    } else {
      for (std::size_t i = 0; i < field.value.size(); ++i) {
        const YAML::Node node = field.value[i];
        const Field wall_field{node, lineOf(node), fmt::format("world.walls[{}]", i)};
        if (!node.IsSequence() || node.size() != 2) {
          error(wall_field.line, fmt::format("{}: must be a segment [[x1, y1], [x2, y2]] ({})",
                                             wall_field.path, describe(node)));
          continue;
        }
        const auto start = vector2(Field{node[0], wall_field.line, wall_field.path + "[0]"}, false);
        const auto end = vector2(Field{node[1], wall_field.line, wall_field.path + "[1]"}, false);
        if (!start || !end) continue;
        if ((*end - *start).norm() <= 0.0) {
          error(wall_field.line,
                fmt::format("{}: has zero length ({})", wall_field.path, describe(node)));
          continue;
        }
        scene.walls.push_back({*start, *end});
        wall_lines_.push_back(wall_field.line);
      }
    }
  }
  if (world.count("objects")) parseObjects(world.at("objects"), scene);
}

void Parser::parseObjects(const Field& field, Scene& scene) {
  if (!field.value.IsSequence()) {
    error(field.line, fmt::format("world.objects: must be a list ({})", describe(field.value)));
    return;
  }
  static const std::map<std::string, std::vector<std::string>> keys_by_type = {
      {"desk", {"type", "center", "size", "height", "yaw_deg", "legs", "leg_width"}},
      {"box", {"type", "center", "size", "height", "yaw_deg"}},
      {"cylinder", {"type", "center", "radius", "height"}},
  };
  for (std::size_t i = 0; i < field.value.size(); ++i) {
    const YAML::Node node = field.value[i];
    const std::string path = fmt::format("world.objects[{}]", i);
    const int line = lineOf(node);
    if (!node.IsMap()) {
      error(line,
            fmt::format("{}: must be a mapping {{type: ..., ...}} ({})", path, describe(node)));
      continue;
    }
    // Learn the type first so the keys can be checked against it.
    std::string type_name;
    const YAML::Node type_node = node["type"];
    if (type_node.IsDefined() && type_node.IsScalar()) type_name = type_node.Scalar();
    const auto type_keys = keys_by_type.find(type_name);
    if (!type_node.IsDefined()) {
      fields(node, path,
             {"type", "center", "size", "radius", "height", "yaw_deg", "legs", "leg_width"});
      error(line, fmt::format("missing required key '{}.type' (desk, box or cylinder)", path));
      continue;
    }
    if (type_keys == keys_by_type.end()) {
      fields(node, path,
             {"type", "center", "size", "radius", "height", "yaw_deg", "legs", "leg_width"});
      error(lineOf(type_node),
            fmt::format("{}.type: must be desk, box or cylinder ({})", path, describe(type_node)));
      continue;
    }
    const Fields object_fields = fields(node, path + " (" + type_name + ")", type_keys->second);
    SceneObject object;
    object.type = type_name == "desk"  ? ObjectType::Desk
                  : type_name == "box" ? ObjectType::Box
                                       : ObjectType::Cylinder;
    bool ok = true;
    auto fieldOf = [&](const std::string& key) {
      Field f = object_fields.at(key);
      f.path = path + "." + key;
      return f;
    };
    // Reads `key` with `reader` into `target`; a missing required key or a bad value clears ok.
    auto read = [&](const std::string& key, bool required, auto reader, auto& target) {
      if (!object_fields.count(key)) {
        if (required) ok = require(object_fields, key, line, path) && ok;
        return;
      }
      if (const auto value = reader(fieldOf(key))) {
        target = *value;
      } else {
        ok = false;
      }
    };
    auto pair = [&](const Field& f) { return vector2(f, false); };
    auto positive_pair = [&](const Field& f) { return vector2(f, true); };
    auto positive_number = [&](const Field& f) { return positive(f); };
    auto any_number = [&](const Field& f) { return number(f); };
    auto flag = [&](const Field& f) { return boolean(f); };
    read("center", true, pair, object.center);
    read("height", true, positive_number, object.height);
    if (object.type == ObjectType::Cylinder) {
      read("radius", true, positive_number, object.radius);
    } else {
      read("size", true, positive_pair, object.size);
      double yaw_degrees = 0.0;
      read("yaw_deg", false, any_number, yaw_degrees);
      object.yaw = degreesToRadians(yaw_degrees);
    }
    if (object.type == ObjectType::Desk) {
      read("legs", false, flag, object.legs);
      if (object_fields.count("leg_width")) {
        const Field leg_field = fieldOf("leg_width");
        if (!object.legs) {
          error(leg_field.line,
                fmt::format("{}: only a desk with legs: true has legs", leg_field.path));
          ok = false;
        } else if (const auto width = positive(leg_field)) {
          object.leg_width = *width;
        } else {
          ok = false;
        }
      }
      if (ok && object.legs) {
        if (2.0 * object.leg_width > std::min(object.size.x(), object.size.y())) {
          error(line, fmt::format("{}: legs of {:g} m do not fit under a {:g} x {:g} m top", path,
                                  object.leg_width, object.size.x(), object.size.y()));
          ok = false;
        }
        if (object.height <= kTableTopThickness) {
          error(line,
                fmt::format("{}.height: a table on legs must be taller than its {:g} m top ({:g})",
                            path, kTableTopThickness, object.height));
          ok = false;
        }
      }
    }
    if (ok) {
      scene.objects.push_back(object);
      object_lines_.push_back(line);
    }
  }
}

void Parser::parseRobots(const Field& field, Scene& scene) {
  if (!field.value.IsSequence()) {
    error(field.line, fmt::format("{}: must be a list ({})", field.path, describe(field.value)));
    return;
  }
  std::map<std::string, int> first_line_of_name;
  for (std::size_t i = 0; i < field.value.size(); ++i) {
    const YAML::Node node = field.value[i];
    const std::string path = fmt::format("robots[{}]", i);
    const int line = lineOf(node);
    if (!node.IsMap()) {
      error(line, fmt::format("{}: must be a mapping {{name: ..., type: ..., pose: ...}} ({})",
                              path, describe(node)));
      continue;
    }
    const Fields robot_fields = fields(node, path, {"name", "type", "pose", "partner"});
    if (robot_fields.count("name") && robot_fields.count("type") &&
        robot_fields.at("name").value.IsScalar() && robot_fields.at("type").value.IsScalar()) {
      declared_robots_.emplace(robot_fields.at("name").value.Scalar(),
                               robot_fields.at("type").value.Scalar());
    }
    RobotSpec robot;
    bool ok = true;
    if (require(robot_fields, "name", line, path)) {
      const Field& name_field = robot_fields.at("name");
      if (const auto name = text(name_field)) {
        robot.name = *name;
        if (!isIdentifier(*name, true)) {
          error(name_field.line,
                fmt::format("{}.name: must match [A-Za-z0-9_]+ ({})", path, *name));
          ok = false;
        } else if (first_line_of_name.count(*name)) {
          error(name_field.line, fmt::format("{}.name: duplicate robot name '{}' (first at {})",
                                             path, *name, lineName(first_line_of_name[*name])));
          ok = false;
        } else {
          first_line_of_name[*name] = name_field.line;
        }
      } else {
        ok = false;
      }
    } else {
      ok = false;
    }
    if (require(robot_fields, "type", line, path)) {
      const Field& type_field = robot_fields.at("type");
      const std::string type = type_field.value.IsScalar() ? type_field.value.Scalar() : "";
      if (type == "ugv") {
        robot.type = RobotType::Ugv;
      } else if (type == "mav") {
        robot.type = RobotType::Mav;
      } else {
        error(type_field.line,
              fmt::format("{}.type: must be ugv or mav ({})", path, describe(type_field.value)));
        ok = false;
      }
    } else {
      ok = false;
    }
    if (require(robot_fields, "pose", line, path)) {
      const Field& pose_field = robot_fields.at("pose");
      if (!pose_field.value.IsSequence() || pose_field.value.size() != 3) {
        error(pose_field.line, fmt::format("{}.pose: must be [x, y, yaw_deg] ({})", path,
                                           describe(pose_field.value)));
        ok = false;
      } else {
        double values[3] = {0, 0, 0};
        for (int k = 0; k < 3; ++k) {
          const auto value = number(
              Field{pose_field.value[k], pose_field.line, fmt::format("{}.pose[{}]", path, k)});
          if (value)
            values[k] = *value;
          else
            ok = false;
        }
        robot.position = Eigen::Vector2d(values[0], values[1]);
        robot.yaw = degreesToRadians(values[2]);
      }
    } else {
      ok = false;
    }
    if (robot_fields.count("partner")) {
      const Field& partner_field = robot_fields.at("partner");
      if (const auto partner = text(partner_field))
        robot.partner = *partner;
      else
        ok = false;
    }
    if (ok) {
      scene.robots.push_back(robot);
      robot_lines_.push_back({robot_fields.at("pose").line, robot_fields.count("partner")
                                                                ? robot_fields.at("partner").line
                                                                : line});
    }
  }
}

void Parser::checkPartners(const Scene& scene, int robots_line) {
  std::map<std::string, std::string> mav_of_ugv;
  bool has_ugv = false;
  for (std::size_t i = 0; i < scene.robots.size(); ++i) {
    const RobotSpec& robot = scene.robots[i];
    const int line = robot_lines_[i].partner;
    if (robot.type == RobotType::Ugv) {
      has_ugv = true;
      if (!robot.partner.empty()) {
        error(line, fmt::format(
                        "robot '{}': partner is for MAVs; a UGV's partner is the MAV that names it",
                        robot.name));
      }
      continue;
    }
    if (robot.partner.empty()) {
      error(line, fmt::format("robot '{}': a MAV needs a UGV partner (missing key 'partner')",
                              robot.name));
      continue;
    }
    const RobotSpec* partner = scene.findRobot(robot.partner);
    if (partner == nullptr && declared_robots_.count(robot.partner)) {
      continue;  // the partner's own entry has an error, reported there
    }
    if (partner == nullptr) {
      error(line, fmt::format("robot '{}': partner '{}' is not a robot of this scene", robot.name,
                              robot.partner));
    } else if (partner->type != RobotType::Ugv) {
      error(line,
            fmt::format("robot '{}': partner '{}' is a MAV, not a UGV", robot.name, robot.partner));
    } else if (mav_of_ugv.count(robot.partner)) {
      error(line,
            fmt::format("robot '{}': UGV '{}' is already the partner of MAV '{}' (one MAV per UGV)",
                        robot.name, robot.partner, mav_of_ugv[robot.partner]));
    } else {
      mav_of_ugv[robot.partner] = robot.name;
    }
  }
  for (const auto& [name, type] : declared_robots_) has_ugv = has_ugv || type == "ugv";
  if (!has_ugv) error(robots_line, "robots: the scene needs at least one UGV");
}

void Parser::checkPlacement(const Scene& scene) {
  constexpr double kEpsilon = 1e-9;
  auto inside = [&](const Eigen::Vector2d& point) {
    if ((point.array() < scene.bounds_min.array() - kEpsilon).any()) return false;
    if ((point.array() > scene.bounds_max.array() + kEpsilon).any()) return false;
    return true;
  };
  auto on_unknown_map_cell = [&](const Eigen::Vector2d& point) {
    if (!scene.map_image) return false;
    const MapImage& map = *scene.map_image;
    const Eigen::Vector2d cell = (point - map.origin) / map.resolution;
    const int column = std::clamp(static_cast<int>(std::floor(cell.x())), 0, map.width - 1);
    const int row = std::clamp(static_cast<int>(std::floor(cell.y())), 0, map.height - 1);
    return map.at(column, row) == MapCell::Unknown;
  };
  auto fmt_point = [](const Eigen::Vector2d& p) { return fmt::format("{:g}, {:g}", p.x(), p.y()); };
  for (std::size_t i = 0; i < scene.walls.size(); ++i) {
    for (const Eigen::Vector2d& end : {scene.walls[i].start, scene.walls[i].end}) {
      if (!inside(end)) {
        error(wall_lines_[i],
              fmt::format("world.walls[{}]: end ({}) is outside the world", i, fmt_point(end)));
        break;
      }
    }
  }
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    Eigen::Vector2d lower, upper;
    bool outside = false;
    for (const Solid& solid : objectSolids(scene.objects[i], static_cast<int>(i))) {
      solid.footprintBounds(lower, upper);
      if (!inside(lower) || !inside(upper)) outside = true;
    }
    if (outside || on_unknown_map_cell(scene.objects[i].center)) {
      error(object_lines_[i],
            fmt::format("world.objects[{}]: {} at ({}) is outside the world", i,
                        toString(scene.objects[i].type), fmt_point(scene.objects[i].center)));
    }
  }
  const std::vector<Solid> solids = sceneSolids(scene);
  auto describe_solid = [&](const Solid& solid) {
    switch (solid.source) {
      case SolidSource::OuterWall:
        return std::string("an outer wall");
      case SolidSource::Wall:
        return fmt::format("world.walls[{}] ({})", solid.source_index,
                           lineName(wall_lines_[solid.source_index]));
      case SolidSource::MapCells:
        return std::string("an occupied cell of the map image");
      case SolidSource::Object:
        return fmt::format("world.objects[{}], a {} ({})", solid.source_index,
                           toString(scene.objects[solid.source_index].type),
                           lineName(object_lines_[solid.source_index]));
    }
    return std::string("an obstacle");
  };
  for (std::size_t i = 0; i < scene.robots.size(); ++i) {
    const RobotSpec& robot = scene.robots[i];
    const int line = robot_lines_[i].pose;
    if (!inside(robot.position) || on_unknown_map_cell(robot.position)) {
      error(line, fmt::format("robot '{}': start ({}) is outside the world", robot.name,
                              fmt_point(robot.position)));
      continue;
    }
    const double radius = defaultFootprintRadius(robot.type);
    // Robots start on the floor; a table top above a robot's body does not block it.
    const double body_top = defaultBodyHeight(robot.type);
    for (const Solid& solid : solids) {
      if (solid.z_min < body_top && solid.footprintOverlapsDisc(robot.position, radius)) {
        error(line,
              fmt::format(
                  "robot '{}': start ({}) with footprint radius {:g} m is inside an obstacle: {}",
                  robot.name, fmt_point(robot.position), radius, describe_solid(solid)));
        break;
      }
    }
    for (std::size_t j = 0; j < i; ++j) {
      const RobotSpec& other = scene.robots[j];
      const double distance = (robot.position - other.position).norm();
      const double needed = radius + defaultFootprintRadius(other.type);
      if (distance < needed - kEpsilon) {
        error(line, fmt::format("robot '{}': start overlaps robot '{}' ({}): {:.3g} m apart, "
                                "footprints need {:.3g} m",
                                robot.name, other.name, lineName(robot_lines_[j].pose), distance,
                                needed));
      }
    }
  }
}

std::string formatNumber(double value) { return fmt::format("{}", value); }
std::string formatPair(const Eigen::Vector2d& value) {
  return "[" + formatNumber(value.x()) + ", " + formatNumber(value.y()) + "]";
}

bool yawEqual(double a, double b) { return std::abs(a - b) <= kYawTolerance; }

}  // namespace

bool WallSegment::operator==(const WallSegment& other) const {
  return start == other.start && end == other.end;
}

bool SceneObject::operator==(const SceneObject& other) const {
  return type == other.type && center == other.center && size == other.size &&
         radius == other.radius && height == other.height && yawEqual(yaw, other.yaw) &&
         legs == other.legs && leg_width == other.leg_width;
}

bool RobotSpec::operator==(const RobotSpec& other) const {
  return name == other.name && type == other.type && position == other.position &&
         yawEqual(yaw, other.yaw) && partner == other.partner;
}

bool MapImage::operator==(const MapImage& other) const {
  return yaml_path == other.yaml_path && resolution == other.resolution && origin == other.origin &&
         width == other.width && height == other.height && cells == other.cells;
}

bool Scene::operator==(const Scene& other) const {
  return name == other.name && seed == other.seed && bounds_min == other.bounds_min &&
         bounds_max == other.bounds_max && wall_height == other.wall_height &&
         wall_thickness == other.wall_thickness && walls == other.walls &&
         map_image == other.map_image && objects == other.objects && robots == other.robots &&
         robot_settings == other.robot_settings && sensors == other.sensors &&
         planner == other.planner;
}

const RobotSpec* Scene::findRobot(const std::string& robot_name) const {
  for (const RobotSpec& robot : robots) {
    if (robot.name == robot_name) return &robot;
  }
  return nullptr;
}


std::string SceneOverride::option() const { return "--set " + key + "=" + value; }

std::string toString(ObjectType type) {
  switch (type) {
    case ObjectType::Desk:
      return "desk";
    case ObjectType::Box:
      return "box";
    case ObjectType::Cylinder:
      return "cylinder";
  }
  return "unknown";
}

std::string toString(RobotType type) { return type == RobotType::Ugv ? "ugv" : "mav"; }

Scene parseScene(const std::string& text, const std::string& display_name,
                 const std::filesystem::path& base_directory) {
  return parseScene(text, display_name, base_directory, {});
}

Scene parseScene(const std::string& text, const std::string& display_name,
                 const std::filesystem::path& base_directory,
                 const std::vector<SceneOverride>& overrides) {
  return Parser(display_name, base_directory).parse(text, overrides);
}

Scene loadScene(const std::filesystem::path& file) { return loadScene(file, {}); }

Scene loadScene(const std::filesystem::path& file, const std::vector<SceneOverride>& overrides) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) {
    throw SceneError(
        {{file.string(), 1, "cannot read the scene file (not found or not a regular file)"}});
  }
  std::ifstream stream(file, std::ios::binary);
  std::stringstream buffer;
  buffer << stream.rdbuf();
  if (!stream) throw SceneError({{file.string(), 1, "cannot read the scene file"}});
  Scene scene = parseScene(buffer.str(), file.string(), file.parent_path(), overrides);
  scene.source_file = file;
  return scene;
}

namespace {
// A settings tree as block YAML, `indent` spaces deep.
void writeSettings(const Settings& node, int indent, std::string& out) {
  for (const auto& [key, child] : node.entries) {
    out += std::string(static_cast<std::size_t>(indent), ' ') + key + ":";
    if (child.kind == Settings::Kind::Map) {
      out += child.entries.empty() ? " {}\n" : "\n";
      writeSettings(child, indent + 2, out);
    } else {
      out += " " + child.value + "\n";
    }
  }
}
}  // namespace

std::string writeScene(const Scene& scene) {
  std::string out;
  out += "name: " + scene.name + "\n";
  out += "seed: " + std::to_string(scene.seed) + "\n";
  out += "world:\n";
  if (scene.map_image) {
    out += "  map_image: " + scene.map_image->yaml_path + "\n";
  } else {
    out += "  size: " + formatPair(scene.bounds_max - scene.bounds_min) + "\n";
  }
  out += "  wall_height: " + formatNumber(scene.wall_height) + "\n";
  out += "  wall_thickness: " + formatNumber(scene.wall_thickness) + "\n";
  if (!scene.walls.empty()) {
    out += "  walls:\n";
    for (const WallSegment& wall : scene.walls)
      out += "    - [" + formatPair(wall.start) + ", " + formatPair(wall.end) + "]\n";
  }
  if (!scene.objects.empty()) {
    out += "  objects:\n";
    for (const SceneObject& object : scene.objects) {
      out += "    - {type: " + toString(object.type) + ", center: " + formatPair(object.center);
      if (object.type == ObjectType::Cylinder) {
        out += ", radius: " + formatNumber(object.radius);
      } else {
        out += ", size: " + formatPair(object.size) +
               ", yaw_deg: " + formatNumber(radiansToDegrees(object.yaw));
      }
      out += ", height: " + formatNumber(object.height);
      if (object.type == ObjectType::Desk && object.legs) {
        out += ", legs: true, leg_width: " + formatNumber(object.leg_width);
      }
      out += "}\n";
    }
  }
  out += "robots:\n";
  // With settings, the mapping form: the list under `fleet`, then the settings.
  const bool mapping = !scene.robot_settings.entries.empty();
  if (mapping) out += std::string("  ") + kRobotListKey + ":\n";
  for (const RobotSpec& robot : scene.robots) {
    out += std::string(mapping ? "    " : "") + "  - {name: " + robot.name + ", type: " + toString(robot.type) + ", pose: [" +
           formatNumber(robot.position.x()) + ", " + formatNumber(robot.position.y()) + ", " +
           formatNumber(radiansToDegrees(robot.yaw)) + "]";
    if (!robot.partner.empty()) out += ", partner: " + robot.partner;
    out += "}\n";
  }
  if (mapping) writeSettings(scene.robot_settings, 2, out);
  if (!scene.sensors.entries.empty()) {
    out += "sensors:\n";
    writeSettings(scene.sensors, 2, out);
  }
  if (!scene.planner.entries.empty()) {
    out += "planner:\n";
    writeSettings(scene.planner, 2, out);
  }
  return out;
}

}  // namespace ugvmav::world
