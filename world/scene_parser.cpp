// The scene parser's core: fields, values, settings sections, the document and its overrides.
#include "world/scene_parser.hpp"

#include <fstream>

namespace ugvmav::world::scene_parsing {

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
        error(field.line,
              fmt::format("missing required key 'robots.{}' (the robot list)", kRobotListKey));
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

}  // namespace ugvmav::world::scene_parsing
