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
