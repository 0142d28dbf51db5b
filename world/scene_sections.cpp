// The scene parser's sections: world:, objects:, robots:, partners and the start placement.
#include <fstream>

#include "world/scene_parser.hpp"

namespace ugvmav::world::scene_parsing {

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
    if (const Solid* solid = solidAtStart(solids, robot.position, robot.type)) {
      error(line,
            fmt::format(
                "robot '{}': start ({}) with footprint radius {:g} m is inside an obstacle: {}",
                robot.name, fmt_point(robot.position), radius, describe_solid(*solid)));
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

}  // namespace ugvmav::world::scene_parsing
