#include "tools/cli/cli_common.hpp"

#include <catch2/catch.hpp>

namespace tools = ugvmav::tools;
namespace world = ugvmav::world;

namespace {

const std::string kScene = std::string(UGVMAV_SOURCE_DIR) + "/assets/scenes/office_1.yaml";

// The diagnostics of loading `file` with `set_options`, which must fail with a SceneError.
std::vector<std::string> errorsOf(const std::string& file,
                                  const std::vector<std::string>& set_options) {
  std::vector<std::string> result;
  try {
    tools::loadScene(file, set_options);
    FAIL("scene was accepted");
  } catch (const world::SceneError& error) {
    for (const auto& diagnostic : error.diagnostics()) result.push_back(diagnostic.str());
  }
  return result;
}

}  // namespace

TEST_CASE("set option text splits at the first = and malformed text is an InputError") {
  const world::SceneOverride parsed = tools::parseSetOption("planner.ip={node_limit: 5}=x");
  CHECK(parsed.key == "planner.ip");
  CHECK(parsed.value == "{node_limit: 5}=x");
  CHECK(tools::parseSetOption("seed=").value.empty());
  for (const std::string text :
       {"", "seed", "=7", ".seed=7", "seed.=7", "planner..ip=1", "a b=1", "se$ed=1"}) {
    INFO(text);
    try {
      tools::loadScene(kScene, {"seed=2", text});
      FAIL("accepted");
    } catch (const tools::InputError& error) {
      CHECK(std::string(error.what()) == "--set: must be key=value (" + text + ")");
    }
  }
}

TEST_CASE("set options reach the scene, planner and sensors settings") {
  const tools::LoadedScene plain = tools::loadScene(kScene);
  const tools::LoadedScene loaded = tools::loadScene(
      kScene, {"seed=7", "planner.constraints=relaxed", "planner.pose_noise.enabled=true",
               "planner.ip.node_limit=500", "sensors.lrf.rate=20",
               "sensors.robots.ugv1.lrf.beams=181", "world.wall_height=3"});
  CHECK(loaded.scene.seed == 7);
  CHECK(loaded.scene.wall_height == 3.0);
  CHECK(loaded.planner.planning.relaxed);
  CHECK(loaded.planner.mapping.pose_noise.enabled);
  CHECK(loaded.planner.ip.node_limit == 500);
  CHECK(loaded.sensors.defaults.lrf.rate == 20.0);
  CHECK(loaded.sensors.forRobot("ugv1").lrf.beams == 181);
  CHECK(loaded.sensors.forRobot("ugv2").lrf.beams == plain.sensors.forRobot("ugv2").lrf.beams);
  // The one-argument form is the same as no --set.
  CHECK(tools::loadScene(kScene, {}).scene == plain.scene);
}

TEST_CASE("bad --set values and keys read like the file's errors, naming the option") {
  CHECK(
      errorsOf(kScene, {"planner.constraints=loose"}) ==
      std::vector<std::string>{
          "--set planner.constraints=loose: planner.constraints: must be full or relaxed (loose)"});
  CHECK(errorsOf(kScene, {"planner.constraint=full"}) ==
        std::vector<std::string>{"--set planner.constraint=full: unknown key "
                                 "'planner.constraint' (did you mean 'planner.constraints'?)"});
  CHECK(errorsOf(kScene, {"sensors.lrf.beams=1.5"}) ==
        std::vector<std::string>{
            "--set sensors.lrf.beams=1.5: sensors.lrf.beams: must be a whole number (1.5)"});
  CHECK(errorsOf(kScene, {"sensors.robots.nobody.lrf.beams=10"}) ==
        std::vector<std::string>{"--set sensors.robots.nobody.lrf.beams=10: "
                                 "sensors.robots.nobody: 'nobody' is not a robot of this scene"});
  // A key below robots makes the robot list robots.fleet: robots.ugv1 is no fleet setting.
  CHECK(errorsOf(kScene, {"robots.ugv1.pose=[1, 1, 0]"}) ==
        std::vector<std::string>{"--set robots.ugv1.pose=[1, 1, 0]: unknown key 'robots.ugv1' "
                                 "(did you mean 'robots.ugv'?)"});
  CHECK(errorsOf(kScene, {"robots.fleet.ugv1=1"}) ==
        std::vector<std::string>{"--set robots.fleet.ugv1=1: cannot set 'robots.fleet.ugv1': "
                                 "'robots.fleet' is a list, not a mapping (--set reaches mapping "
                                 "keys only)"});
  CHECK(errorsOf(kScene, {"robots.mav.pose_drift=maybe"}) ==
        std::vector<std::string>{"--set robots.mav.pose_drift=maybe: robots.mav.pose_drift: must "
                                 "be true or false (maybe)"});
}

TEST_CASE("problems in the file keep FILE:LINE next to those of --set") {
  const std::string file = std::string(UGVMAV_SOURCE_DIR) + "/tests/scenes/bad/planner_values.yaml";
  const auto errors = errorsOf(file, {"planner.constraints=full", "planner.min_gain=x"});
  REQUIRE(errors.size() == 3);
  CHECK(errors[0] == file +
                         ":13: planner.passive_depth_detection: must be true or false "
                         "(sometimes)");
  CHECK(errors[1].find(file + ":14: planner.ip.node_limit:") == 0);
  CHECK(errors[2].find("--set planner.min_gain=x: planner.min_gain: must be a number (x)") == 0);
}
