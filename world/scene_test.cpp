#include "world/scene.hpp"

#include <catch2/catch.hpp>
#include <cmath>

namespace world = ugvmav::world;

namespace {

const std::string kExample = R"(name: example_1
seed: 7
world:
  size: [20.0, 14.0]
  wall_height: 2.5
  wall_thickness: 0.1
  walls:
    - [[8.0, 0.0], [8.0, 9.0]]
  objects:
    - {type: desk, center: [3.0, 4.0], size: [1.6, 0.8], height: 0.75, yaw_deg: 0}
    - {type: desk, center: [6.0, 4.0], size: [1.2, 0.7], height: 0.72, legs: true}
    - {type: box, center: [12.0, 2.0], size: [0.5, 0.5], height: 1.9}
    - {type: cylinder, center: [15.0, 6.0], radius: 0.25, height: 0.9}
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.6, 90], partner: ugv1}
sensors: {}
planner: {}
)";

world::Scene parse(const std::string& text) {
  return world::parseScene(text, "test.yaml", UGVMAV_SOURCE_DIR);
}

// The diagnostics of a scene that must fail.
std::vector<world::SceneDiagnostic> errorsOf(const std::string& text) {
  try {
    parse(text);
  } catch (const world::SceneError& error) {
    return error.diagnostics();
  }
  FAIL("scene was accepted");
  return {};
}

}  // namespace

TEST_CASE("the example scene of the schema parses into the model") {
  const world::Scene scene = parse(kExample);
  CHECK(scene.name == "example_1");
  CHECK(scene.seed == 7);
  CHECK(scene.bounds_min == Eigen::Vector2d(0, 0));
  CHECK(scene.bounds_max == Eigen::Vector2d(20, 14));
  REQUIRE(scene.walls.size() == 1);
  CHECK(scene.walls[0].end == Eigen::Vector2d(8, 9));
  REQUIRE(scene.objects.size() == 4);
  CHECK(scene.objects[1].legs);
  CHECK(scene.objects[1].leg_width == 0.05);
  CHECK(scene.objects[3].type == world::ObjectType::Cylinder);
  CHECK(scene.objects[3].radius == 0.25);
  REQUIRE(scene.robots.size() == 2);
  CHECK(scene.robots[1].partner == "ugv1");
  CHECK(scene.robots[1].yaw == Approx(M_PI / 2));
  CHECK(scene.findRobot("mav1") == &scene.robots[1]);
  CHECK(scene.findRobot("mav9") == nullptr);
}

TEST_CASE("defaults apply to optional keys") {
  const world::Scene scene = parse(R"(name: small
world: {size: [4, 3]}
robots: [{name: u, type: ugv, pose: [1, 1, 0]}]
)");
  CHECK(scene.seed == 1);
  CHECK(scene.wall_height == 2.5);
  CHECK(scene.wall_thickness == 0.1);
  CHECK(scene.objects.empty());
}

TEST_CASE("scenes round trip through writeScene") {
  const std::vector<std::string> scenes = {"office_1", "office_2", "office_3",
                                           "eb_room_with_corner"};
  for (const std::string& name : scenes) {
    DYNAMIC_SECTION(name) {
      const std::filesystem::path file =
          std::filesystem::path(UGVMAV_SOURCE_DIR) / "assets/scenes" / (name + ".yaml");
      const world::Scene original = world::loadScene(file);
      const std::string text = world::writeScene(original);
      const world::Scene again = world::parseScene(text, "written.yaml", file.parent_path());
      CHECK(again == original);
      CHECK(world::writeScene(again) == text);
    }
  }
  const world::Scene example = parse(kExample);
  CHECK(parse(world::writeScene(example)) == example);
}

TEST_CASE("an unknown key suggests the closest known one") {
  const auto errors = errorsOf(R"(name: x
world:
  size: [4, 3]
  wall_heigth: 2.0
robots: [{name: u, type: ugv, pose: [1, 1, 0]}]
)");
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].line == 4);
  CHECK(errors[0].str() ==
        "test.yaml:4: unknown key 'world.wall_heigth' (did you mean 'world.wall_height'?)");
}

TEST_CASE("all errors are reported, unknown keys first, each group in line order") {
  const auto errors = errorsOf(R"(name: x
world:
  size: [4, -3]
  objects:
    - {type: box, center: [1, 1], size: [0.5, 0.5], height: 0}
    - {type: desk, center: [2, 2], size: [1, 0.5], height: 0.7, radius: 3}
robots:
  - {name: u, type: ugv, pose: [1, 1, 0], colour: red}
  - {name: m, type: mav, pose: [2, 1, 0]}
)");
  REQUIRE(errors.size() == 5);
  CHECK(errors[0].line == 6);
  CHECK_THAT(errors[0].message, Catch::Contains("unknown key 'world.objects[1] (desk).radius'"));
  CHECK(errors[1].line == 8);
  CHECK_THAT(errors[1].message, Catch::Contains("unknown key 'robots[0].colour'"));
  CHECK(errors[2].line == 3);
  CHECK_THAT(errors[2].message, Catch::Contains("world.size[1]: must be positive (-3)"));
  CHECK(errors[3].line == 5);
  CHECK_THAT(errors[3].message, Catch::Contains("height: must be positive (0)"));
  CHECK(errors[4].line == 9);
  CHECK_THAT(errors[4].message, Catch::Contains("needs a UGV partner"));
}

TEST_CASE("a table top must be wider than two legs") {
  const auto errors = errorsOf(R"(name: x
world:
  size: [4, 3]
  objects:
    - {type: desk, center: [2, 2], size: [0.08, 0.5], height: 0.7, legs: true}
robots: [{name: u, type: ugv, pose: [0.5, 0.5, 0]}]
)");
  REQUIRE(errors.size() == 1);
  CHECK_THAT(errors[0].message, Catch::Contains("do not fit"));
}

TEST_CASE("a robot may start under a table between its legs but not on a leg") {
  const std::string base = R"(name: x
world:
  size: [6, 6]
  objects:
    - {type: desk, center: [3, 3], size: [2.0, 2.0], height: 0.74, legs: true}
robots: [{name: u, type: ugv, pose: [)";
  CHECK_NOTHROW(parse(base + "3, 3, 0]}]\n"));
  const auto errors = errorsOf(base + "2.1, 2.1, 0]}]\n");
  REQUIRE(errors.size() == 1);
  CHECK_THAT(errors[0].message,
             Catch::Contains("inside an obstacle: world.objects[0], a desk (line 5)"));
}

TEST_CASE("a robot touching a wall is not inside it, one overlapping it is") {
  const std::string base = "name: x\nworld: {size: [6, 6]}\nrobots: [{name: u, type: ugv, pose: [";
  CHECK_NOTHROW(parse(base + "0.25, 3, 0]}]\n"));
  CHECK(errorsOf(base + "0.2, 3, 0]}]\n").size() == 1);
}

namespace {

// A scene file's text for the --set tests: line 9 holds the planner's `replan` key.
const std::string kOverrideBase = R"(name: base
seed: 3
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
planner:
  replan: all_arrived
  min_gain: 2
)";

world::Scene parseWith(const std::string& text,
                       const std::vector<world::SceneOverride>& overrides) {
  return world::parseScene(text, "test.yaml", UGVMAV_SOURCE_DIR, overrides);
}

// The diagnostics of a scene with overrides that must fail.
std::vector<world::SceneDiagnostic> errorsWith(const std::string& text,
                                               const std::vector<world::SceneOverride>& overrides) {
  try {
    parseWith(text, overrides);
  } catch (const world::SceneError& error) {
    return error.diagnostics();
  }
  FAIL("scene was accepted");
  return {};
}

}  // namespace

TEST_CASE("a --set override changes a top-level key, and a later one wins") {
  CHECK(parseWith(kOverrideBase, {{"seed", "7"}}).seed == 7);
  CHECK(parseWith(kOverrideBase, {{"seed", "7"}, {"seed", "9"}}).seed == 9);
  CHECK(parseWith(kOverrideBase, {{"name", "other"}}).name == "other");
  // Without overrides the scene is the same as parsed without them.
  CHECK(parseWith(kOverrideBase, {}) == parse(kOverrideBase));
  CHECK(parseWith(kOverrideBase, {}).override_lines.empty());
}

TEST_CASE("a --set override replaces a nested planner key in place and keeps the others") {
  const world::Scene scene = parseWith(kOverrideBase, {{"planner.replan", "on_arrival"}});
  REQUIRE(scene.planner.entries.size() == 2);
  CHECK(scene.planner.entries[0].first == "replan");
  CHECK(scene.planner.entries[0].second.value == "on_arrival");
  CHECK(scene.planner.entries[1].first == "min_gain");
  CHECK(scene.planner.entries[1].second.value == "2");
  CHECK(scene.planner.entries[1].second.line == 10);  // untouched keys keep their file line
  REQUIRE(scene.override_lines.size() == 1);
  CHECK(scene.override_lines[0].option == "--set planner.replan=on_arrival");
  CHECK(scene.planner.entries[0].second.line == scene.override_lines[0].first_line);
  CHECK(scene.override_lines[0].first_line > 11);
}

TEST_CASE("set overrides create missing sections and keys, with YAML values") {
  const world::Scene scene = parseWith(kOverrideBase, {{"sensors.lrf.rate", "20"},
                                                       {"sensors.robots.ugv1.lrf.beams", "181"},
                                                       {"planner.pose_noise.enabled", "true"},
                                                       {"planner.ip", "{node_limit: 500}"},
                                                       {"world.size", "[30, 20]"},
                                                       {"world.wall_height", "3"}});
  const world::Settings* rate = scene.sensors.find("lrf");
  REQUIRE(rate != nullptr);
  REQUIRE(rate->find("rate") != nullptr);
  CHECK(rate->find("rate")->value == "20");
  const world::Settings* robots = scene.sensors.find("robots");
  REQUIRE(robots != nullptr);
  REQUIRE(robots->find("ugv1") != nullptr);
  REQUIRE(robots->find("ugv1")->find("lrf") != nullptr);
  CHECK(robots->find("ugv1")->find("lrf")->find("beams")->value == "181");
  REQUIRE(scene.planner.find("pose_noise") != nullptr);
  CHECK(scene.planner.find("pose_noise")->find("enabled")->value == "true");
  REQUIRE(scene.planner.find("ip") != nullptr);
  CHECK(scene.planner.find("ip")->find("node_limit")->value == "500");
  CHECK(scene.bounds_max == Eigen::Vector2d(30, 20));
  CHECK(scene.wall_height == 3.0);

  // A file without a planner: section, or with an empty one, gets one.
  const std::string without_planner = kOverrideBase.substr(0, kOverrideBase.find("planner:"));
  const world::Scene created = parseWith(without_planner, {{"planner.replan", "on_arrival"}});
  REQUIRE(created.planner.find("replan") != nullptr);
  CHECK(created.planner.find("replan")->value == "on_arrival");
  const world::Scene from_empty =
      parseWith(without_planner + "planner:\n", {{"planner.ip.node_limit", "500"}});
  REQUIRE(from_empty.planner.find("ip") != nullptr);
  CHECK(from_empty.planner.find("ip")->find("node_limit")->value == "500");
}

TEST_CASE("a --set value that fails validation names the option, not a file line") {
  auto errors = errorsWith(kOverrideBase, {{"world.wall_height", "30"}});
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].file == "--set world.wall_height=30");
  CHECK(errors[0].line == 0);
  CHECK(errors[0].str() ==
        "--set world.wall_height=30: world.wall_height: must be at most 20 m (30)");

  errors = errorsWith(kOverrideBase, {{"seed", "-1"}});
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].str() == "--set seed=-1: seed: must be a whole number from 0 to 2^64-1 (-1)");

  // An empty value is null, reported as empty.
  errors = errorsWith(kOverrideBase, {{"world.size", ""}});
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].str() ==
        "--set world.size=: world.size: must be a pair [a, b] of numbers (empty)");

  // Inside a whole list given by --set, problems and cross-references name the option too.
  const std::string robots =
      "[{name: u, type: ugv, pose: [1, 1, 0]}, {name: u, type: ugv, pose: "
      "[3, 3, 0]}]";
  errors = errorsWith(kOverrideBase, {{"robots", robots}});
  REQUIRE(!errors.empty());
  CHECK(errors[0].str() == "--set robots=" + robots +
                               ": robots[1].name: duplicate robot name 'u' "
                               "(first at --set robots=" +
                               robots + ")");
}

TEST_CASE("an unknown key given by --set gets the did-you-mean message, naming the option") {
  const auto errors = errorsWith(kOverrideBase, {{"world.wal_height", "3"}});
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].str() ==
        "--set world.wal_height=3: unknown key 'world.wal_height' (did you "
        "mean 'world.wall_height'?)");
  const auto top = errorsWith(kOverrideBase, {{"sed", "3"}});
  REQUIRE(top.size() == 1);
  CHECK(top[0].str() == "--set sed=3: unknown key 'sed' (did you mean 'seed'?)");
}

TEST_CASE("settings diagnostics at an overridden key name the option") {
  const world::Scene scene =
      parseWith(kOverrideBase, {{"planner.replann", "on_arrival"}, {"planner.min_gain", "x"}});
  world::SettingsDiagnostics diagnostics(scene);
  diagnostics.checkKeys(scene.planner, "planner", {"replan", "min_gain"});
  diagnostics.error(scene.planner.find("min_gain")->line, "planner.min_gain: must be a number (x)");
  diagnostics.error(scene.planner.find("replan")->line, "planner.replan: a file problem");
  try {
    diagnostics.throwIfAny();
    FAIL("no error");
  } catch (const world::SceneError& error) {
    const auto& all = error.diagnostics();
    REQUIRE(all.size() == 3);
    CHECK(all[0].str() ==
          "--set planner.replann=on_arrival: unknown key 'planner.replann' (did "
          "you mean 'planner.replan'?)");
    // Problems in the file come first, in line order, then those of the overrides.
    CHECK(all[1].str() == "base.yaml:9: planner.replan: a file problem");
    CHECK(all[2].str() == "--set planner.min_gain=x: planner.min_gain: must be a number (x)");
  }
}

TEST_CASE("a --set key cannot go through a list or a single value, nor be malformed") {
  auto errors = errorsWith(kOverrideBase, {{"robots.fleet.foo", "1"}});
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].str() ==
        "--set robots.fleet.foo=1: cannot set 'robots.fleet.foo': 'robots.fleet' is a list, not "
        "a mapping (--set reaches mapping keys only)");
  errors = errorsWith(kOverrideBase, {{"seed.x", "1"}});
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].str() ==
        "--set seed.x=1: cannot set 'seed.x': 'seed' is a single value (3), not a mapping");
  errors = errorsWith(kOverrideBase, {{"planner.replan.x", "1"}});
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].str() ==
        "--set planner.replan.x=1: cannot set 'planner.replan.x': "
        "'planner.replan' is a single value (all_arrived), not a mapping");
  for (const std::string key : {"", ".seed", "seed.", "planner..replan", "a b", "a=b"}) {
    INFO(key);
    errors = errorsWith(kOverrideBase, {{key, "1"}});
    REQUIRE(errors.size() == 1);
    CHECK(errors[0].file == "--set " + key + "=1");
    CHECK(errors[0].message.find("the key must be words") == 0);
  }
  errors = errorsWith(kOverrideBase, {{"planner.ip", "{node_limit: "}});
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].str().find("--set planner.ip={node_limit: : the value is not valid YAML") == 0);
  // Every malformed override is reported, not only the first.
  CHECK(errorsWith(kOverrideBase, {{"seed.x", "1"}, {"robots.fleet.foo", "1"}}).size() == 2);
}

TEST_CASE("a file problem elsewhere keeps its FILE:LINE next to a --set problem") {
  const std::string text = kOverrideBase + "  ip: {node_limit: 1}\n" +
                           "sensors: {lrf: {beams: 3}, lrf: {beams: 4}}\n";  // line 12
  const auto errors = errorsWith(text, {{"world.wall_height", "-1"}});
  REQUIRE(errors.size() == 2);
  CHECK(errors[0].str() == "test.yaml:12: duplicate key 'sensors.lrf' (first at line 12)");
  CHECK(errors[1].str() == "--set world.wall_height=-1: world.wall_height: must be positive (-1)");
}

TEST_CASE("loadScene with --set overrides resolves relative paths against the scene file") {
  const std::filesystem::path file =
      std::filesystem::path(UGVMAV_SOURCE_DIR) / "assets/scenes/eb_room_with_corner.yaml";
  const world::Scene plain = world::loadScene(file);
  const world::Scene scene =
      world::loadScene(file, {{"world.map_image", "../maps/room_with_corner.yaml"},
                              {"world.wall_height", "3"},
                              {"seed", "11"}});
  CHECK(scene.source_file == file);
  REQUIRE(scene.map_image);
  CHECK(scene.map_image->cells == plain.map_image->cells);
  CHECK(scene.wall_height == 3.0);
  CHECK(scene.seed == 11);
  try {
    world::loadScene(file, {{"world.map_image", "../maps/missing.yaml"}});
    FAIL("no error");
  } catch (const world::SceneError& error) {
    REQUIRE(error.diagnostics().size() == 1);
    CHECK(error.diagnostics()[0].file == "--set world.map_image=../maps/missing.yaml");
  }
}

TEST_CASE(
    "a --set override changes only its own key where the file shares a node through an alias") {
  const world::Scene scene =
      parseWith(kOverrideBase + "sensors: {lrf: &shared {rate: 10}, sonar: *shared}\n",
                {{"sensors.lrf.rate", "20"}});
  CHECK(scene.sensors.find("lrf")->find("rate")->value == "20");
  CHECK(scene.sensors.find("sonar")->find("rate")->value == "10");
  CHECK(scene.sensors.find("sonar")->find("rate")->line == 11);
}

TEST_CASE("robots: as a mapping holds the list under fleet and the robot settings beside it") {
  const std::string list = R"(name: pair
world: {size: [10, 8]}
robots:
  - {name: ugv1, type: ugv, pose: [1, 1, 0]}
  - {name: mav1, type: mav, pose: [1, 1.7, 0], partner: ugv1}
)";
  const std::string mapping = R"(name: pair
world: {size: [10, 8]}
robots:
  fleet:
    - {name: ugv1, type: ugv, pose: [1, 1, 0]}
    - {name: mav1, type: mav, pose: [1, 1.7, 0], partner: ugv1}
  mav: {pose_drift: false}
)";
  const world::Scene from_list = world::parseScene(list, "list.yaml", ".");
  const world::Scene from_mapping = world::parseScene(mapping, "mapping.yaml", ".");
  CHECK(from_list.robots == from_mapping.robots);
  CHECK(from_list.robot_settings.entries.empty());
  REQUIRE(from_mapping.robot_settings.find("mav") != nullptr);
  CHECK(from_mapping.robot_settings.find("mav")->find("pose_drift")->value == "false");
  CHECK(from_mapping.robot_settings.find("mav")->line == 7);
  CHECK(from_mapping.robot_settings.find("fleet") == nullptr);
  // Written and read back: the same scene.
  CHECK(world::parseScene(world::writeScene(from_mapping), "again.yaml", ".") == from_mapping);
  CHECK(world::parseScene(world::writeScene(from_list), "again.yaml", ".") == from_list);
  // A key below robots turns the list into the mapping; a list for robots keeps the settings.
  const world::Scene set = parseWith(list, {{"robots.mav.pose_drift", "false"}});
  CHECK(set.robots == from_list.robots);
  CHECK(set.robot_settings == from_mapping.robot_settings);
  const world::Scene moved = parseWith(
      mapping, {{"robots", "[{name: u, type: ugv, pose: [2, 2, 0]}]"}});
  REQUIRE(moved.robots.size() == 1);
  CHECK(moved.robots[0].name == "u");
  CHECK(moved.robot_settings == from_mapping.robot_settings);
  // Without the list, or with a bad one.
  auto errors = errorsWith("name: x\nworld: {size: [4, 4]}\nrobots: {mav: {}}\n", {});
  REQUIRE_FALSE(errors.empty());
  CHECK(errors[0].str() == "test.yaml:3: missing required key 'robots.fleet' (the robot list)");
  errors = errorsWith("name: x\nworld: {size: [4, 4]}\nrobots: {fleet: 3}\n", {});
  REQUIRE_FALSE(errors.empty());
  CHECK(errors[0].str() == "test.yaml:3: robots.fleet: must be a list (3)");
}
