// Unit tests of start drawing: close and far pairs, the pair geometry, reproducible streams,
// and the pair-by-pair search with its restarts.
#include "tools/study/starts.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <vector>

#include "world/geometry.hpp"
#include "world/scene.hpp"

namespace {

using namespace ugvmav;
using namespace ugvmav::tools::study;

world::Scene rectangle() {
  world::Scene scene;
  scene.bounds_min = Eigen::Vector2d(-2.0, 1.0);
  scene.bounds_max = Eigen::Vector2d(8.0, 5.0);
  return scene;
}

struct Pair {
  double ugv_x = 0, ugv_y = 0, ugv_yaw = 0, mav_x = 0, mav_y = 0, mav_yaw = 0;
};

Pair parsePair(const std::string& text, int number) {
  Pair pair;
  const std::string form =
      "{name: ugv" + std::to_string(number) + ", type: ugv, pose: [%lf, %lf, %lf]}, {name: mav" +
      std::to_string(number) + ", type: mav, pose: [%lf, %lf, %lf], partner: ugv" +
      std::to_string(number) + "}";
  REQUIRE(std::sscanf(text.c_str(), form.c_str(), &pair.ugv_x, &pair.ugv_y, &pair.ugv_yaw,
                      &pair.mav_x, &pair.mav_y, &pair.mav_yaw) == 6);
  return pair;
}

TEST_CASE("close starts centre on the first UGV, else on the middle of the world") {
  world::Scene scene = rectangle();
  CHECK(startCentre(scene).isApprox(Eigen::Vector2d(3.0, 3.0)));
  world::RobotSpec mav;
  mav.type = world::RobotType::Mav;
  mav.position = Eigen::Vector2d(7.0, 2.0);
  world::RobotSpec ugv;
  ugv.type = world::RobotType::Ugv;
  ugv.position = Eigen::Vector2d(-1.0, 4.0);
  scene.robots = {mav, ugv};
  CHECK(startCentre(scene).isApprox(Eigen::Vector2d(-1.0, 4.0)));
}

TEST_CASE("a close pair lies within 3 m of the centre, its MAV 0.6 m to the UGV's left") {
  const world::Scene scene = rectangle();
  const Eigen::Vector2d centre(1.0, 2.0);
  world::Rng rng(7);
  for (int i = 0; i < 200; ++i) {
    const Pair pair = parsePair(drawPair(scene, "close", centre, 3, rng), 3);
    CHECK(std::hypot(pair.ugv_x - centre.x(), pair.ugv_y - centre.y()) <= 3.0 + 0.01);
    CHECK(pair.ugv_yaw == pair.mav_yaw);
    CHECK(pair.ugv_yaw >= -180.0);
    CHECK(pair.ugv_yaw <= 180.0);
    CHECK(pair.ugv_yaw == std::round(pair.ugv_yaw));
    CHECK(std::hypot(pair.mav_x - pair.ugv_x, pair.mav_y - pair.ugv_y) ==
          Approx(0.6).margin(0.015));
    // Left of the heading: the cross product of heading and offset is positive.
    const double yaw = pair.ugv_yaw * M_PI / 180.0;
    const double cross =
        std::cos(yaw) * (pair.mav_y - pair.ugv_y) - std::sin(yaw) * (pair.mav_x - pair.ugv_x);
    CHECK(cross > 0.55);
  }
}

TEST_CASE("a far pair's UGV lies anywhere in the world rectangle") {
  const world::Scene scene = rectangle();
  world::Rng rng(11);
  double min_x = 1e9, max_x = -1e9;
  for (int i = 0; i < 500; ++i) {
    const Pair pair = parsePair(drawPair(scene, "far", Eigen::Vector2d::Zero(), 1, rng), 1);
    CHECK(pair.ugv_x >= -2.0);
    CHECK(pair.ugv_x <= 8.0);
    CHECK(pair.ugv_y >= 1.0);
    CHECK(pair.ugv_y <= 5.0);
    min_x = std::min(min_x, pair.ugv_x);
    max_x = std::max(max_x, pair.ugv_x);
  }
  // Spread over the whole rectangle, not around the centre (3 m would give [-3, 3]).
  CHECK(min_x < -1.0);
  CHECK(max_x > 7.0);
}

TEST_CASE("a start configuration's stream depends on the scene, the kind, size and index") {
  const world::Scene scene = rectangle();
  auto first = [&](const std::string& file, const std::string& starts, int size, int start) {
    world::Rng rng = startsStream(file, starts, size, start);
    return drawPair(scene, "far", Eigen::Vector2d::Zero(), 1, rng);
  };
  CHECK(first("office_1.yaml", "far", 2, 0) == first("office_1.yaml", "far", 2, 0));
  CHECK(first("office_1.yaml", "far", 2, 0) != first("office_1.yaml", "far", 2, 1));
  CHECK(first("office_1.yaml", "far", 2, 0) != first("office_1.yaml", "far", 3, 0));
  CHECK(first("office_1.yaml", "far", 2, 0) != first("office_2.yaml", "far", 2, 0));
  CHECK(first("office_1.yaml", "far", 2, 0) != first("office_1.yaml", "close", 2, 0));
}

TEST_CASE("a configuration is drawn pair by pair, again from its first pair when stuck") {
  const world::Scene scene = rectangle();
  SECTION("every list accepted: the pairs in order in one robots value") {
    world::Rng rng(3);
    int calls = 0;
    const auto robots = drawStartConfiguration(scene, "close", 2, rng, [&](const std::string&) {
      ++calls;
      return true;
    });
    REQUIRE(robots);
    CHECK(calls == 2);
    CHECK(robots->front() == '[');
    CHECK(robots->back() == ']');
    const std::size_t ugv1 = robots->find("name: ugv1"), ugv2 = robots->find("name: ugv2");
    CHECK(ugv1 == 2);  // "[{name: ugv1, ..."
    CHECK(ugv2 != std::string::npos);
    CHECK(robots->find("partner: ugv2") > ugv2);
  }
  SECTION("the second pair stuck for 500 tries: one restart") {
    world::Rng rng(3);
    int calls = 0, rejected = 0;
    std::string last;
    const auto robots = drawStartConfiguration(scene, "far", 2, rng, [&](const std::string& list) {
      ++calls;
      last = list;
      if (list.find("ugv2") != std::string::npos && rejected < 600) {
        ++rejected;
        return false;
      }
      return true;
    });
    REQUIRE(robots);
    CHECK(calls == 1 + 500 + 1 + 101);
    CHECK(*robots == last);
  }
  SECTION("nothing accepted: no configuration after 20 restarts of 500 tries") {
    world::Rng rng(3);
    int calls = 0;
    const auto robots = drawStartConfiguration(scene, "close", 3, rng, [&](const std::string&) {
      ++calls;
      return false;
    });
    CHECK_FALSE(robots);
    // Every try that kept clear of the world's outer walls was offered (the others are not).
    CHECK(calls > 0);
    CHECK(calls <= 20 * 500);
  }
}

TEST_CASE("drawn robots keep their clearance from the scene's solids") {
  const world::Scene scene = world::parseScene(R"(name: narrow
world:
  size: [6, 4]
  walls:
    - [[2.0, 0.0], [2.0, 3.0]]
  objects:
    - {type: desk, center: [4.0, 2.0], size: [1.6, 0.8], height: 0.75}
robots:
  - {name: u, type: ugv, pose: [1.0, 2.0, 0]}
)",
                                               "narrow.yaml", ".");
  const std::vector<world::Solid> solids = world::sceneSolids(scene);
  for (int start = 0; start < 20; ++start) {
    world::Rng rng = startsStream("narrow.yaml", "close", 2, start);
    const auto robots =
        drawStartConfiguration(scene, "close", 2, rng, [](const std::string&) { return true; });
    REQUIRE(robots);
    const std::string list = robots->substr(1, robots->size() - 2);
    for (int number = 1; number <= 2; ++number) {
      const std::size_t at = list.find("{name: ugv" + std::to_string(number));
      REQUIRE(at != std::string::npos);
      const Pair pair = parsePair(list.substr(at), number);
      for (const world::Solid& solid : solids) {
        // Positions are rounded to 0.01 m.
        CHECK_FALSE(solid.footprintOverlapsDisc({pair.ugv_x, pair.ugv_y},
                                                0.25 + kStartClearance - 0.01));
        CHECK_FALSE(solid.footprintOverlapsDisc({pair.mav_x, pair.mav_y},
                                                0.26 + kStartClearance - 0.01));
      }
    }
  }
}

}  // namespace
