#include "world/settings.hpp"

#include <catch2/catch.hpp>

#include "world/scene.hpp"

namespace world = ugvmav::world;

namespace {

enum class Mode { Slow, Fast };

// A struct with one field of each key type.
struct Toy {
  double length = 1.5;
  double angle = 0.5 * M_PI;
  int count = 3;
  bool flag = true;
  Mode mode = Mode::Slow;
  struct Inner {
    double weight = 2.0;
  } inner;
};

const world::KeyTable<Toy>& toyKeys() {
  using K = world::KeyMaker<Toy>;
  using world::Range;
  static const world::KeyTable<Toy> keys = [] {
    world::KeyTable<Toy> table = {
        K::number("length", Range::openClosed(0, 10), "m", "a length",
                  [](auto& s) -> auto& { return s.length; }),
        K::angle("angle_deg", Range::closed(-90, 90), "deg", "an angle",
                 [](auto& s) -> auto& { return s.angle; }),
        K::count("count", Range::closed(1, 100), "a count",
                 [](auto& s) -> auto& { return s.count; }),
        K::flag("flag", "a flag", [](auto& s) -> auto& { return s.flag; }),
        K::choice("mode", {"slow", "fast"}, "a choice", [](auto& s) -> auto& { return s.mode; }),
    };
    world::appendKeys(table, "inner",
                      world::KeyTable<Toy::Inner>{world::KeyMaker<Toy::Inner>::number(
                          "weight", Range::atLeast(0), "kg", "a nested number",
                          [](auto& s) -> auto& { return s.weight; })},
                      [](auto& s) -> auto& { return s.inner; });
    return table;
  }();
  return keys;
}

// The scene's planner: section as a settings tree to read the toy table from.
world::Scene sceneWith(const std::string& section) {
  return world::parseScene("name: toy\nworld: {size: [4, 4]}\n"
                           "robots: [{name: u, type: ugv, pose: [1, 1, 0]}]\nplanner:\n" +
                               section,
                           "toy.yaml", ".");
}

// Reads the toy table from `section`; the diagnostics as FILE:LINE: message, or none.
std::vector<std::string> read(const std::string& section, Toy& toy) {
  const world::Scene scene = sceneWith(section);
  world::SettingsDiagnostics diagnostics(scene);
  world::readKeyTable(scene.planner, "toy", toyKeys(), toy, diagnostics);
  std::vector<std::string> messages;
  try {
    diagnostics.throwIfAny();
  } catch (const world::SceneError& error) {
    for (const auto& diagnostic : error.diagnostics()) messages.push_back(diagnostic.str());
  }
  return messages;
}

}  // namespace

TEST_CASE("a key table reads each type into its field") {
  Toy toy;
  CHECK(read("  length: 2.5\n  angle_deg: -45\n  count: 7\n  flag: false\n  mode: fast\n"
             "  inner: {weight: 4}\n",
             toy)
            .empty());
  CHECK(toy.length == 2.5);
  CHECK(toy.angle == -45 * world::kRadiansPerDegree);
  CHECK(toy.count == 7);
  CHECK_FALSE(toy.flag);
  CHECK(toy.mode == Mode::Fast);
  CHECK(toy.inner.weight == 4.0);
  // Keys not named keep their values.
  Toy untouched;
  CHECK(read("  count: 5\n", untouched).empty());
  CHECK(untouched.length == 1.5);
  CHECK(untouched.mode == Mode::Slow);
}

TEST_CASE("a key table reports bad values at FILE:LINE, unknown keys first") {
  Toy toy;
  const auto errors = read(
      "  length: 0\n  angle_deg: 91\n  count: 2.5\n  flag: maybe\n  mode: medium\n"
      "  inner: {weight: -1, wieght: 1}\n  lenght: 1\n  extra: 1\n",
      toy);
  REQUIRE(errors.size() == 9);
  CHECK(errors[0] ==
        "toy.yaml:10: unknown key 'toy.inner.wieght' (did you mean 'toy.inner.weight'?)");
  CHECK(errors[1] == "toy.yaml:11: unknown key 'toy.lenght' (did you mean 'toy.length'?)");
  CHECK(errors[2] ==
        "toy.yaml:12: unknown key 'toy.extra' (known keys: length, angle_deg, count, flag, mode, "
        "inner)");
  CHECK(errors[3] == "toy.yaml:5: toy.length: must lie in (0, 10] (0)");
  CHECK(errors[4] == "toy.yaml:6: toy.angle_deg: must lie in [-90, 90] (91)");
  CHECK(errors[5] == "toy.yaml:7: toy.count: must be a whole number (2.5)");
  CHECK(errors[6] == "toy.yaml:8: toy.flag: must be true or false (maybe)");
  CHECK(errors[7] == "toy.yaml:9: toy.mode: must be slow or fast (medium)");
  CHECK(errors[8] == "toy.yaml:10: toy.inner.weight: must be >= 0 (-1)");
  // Nothing bad was stored.
  CHECK(toy.length == 1.5);
  CHECK(toy.count == 3);
  const auto more =
      read("  length: .inf\n  count: many\n  inner: {weight: -1}\n  mode: [a]\n", toy);
  REQUIRE(more.size() == 4);
  CHECK(more[0] == "toy.yaml:5: toy.length: must be finite (.inf)");
  CHECK(more[1] == "toy.yaml:6: toy.count: must be a number (many)");
  CHECK(more[2] == "toy.yaml:7: toy.inner.weight: must be >= 0 (-1)");
  CHECK(more[3].find("toy.yaml:8: toy.mode: must be slow or fast") == 0);
  CHECK(read("  inner: 3\n", toy) ==
        std::vector<std::string>{"toy.yaml:5: toy.inner: must be a mapping (3)"});
}

TEST_CASE("a key table checks a struct's ranges as validate() does") {
  Toy toy;
  CHECK_NOTHROW(world::checkKeyRanges(toyKeys(), toy, "toy"));
  toy.angle = M_PI;  // 180 degrees
  CHECK_THROWS_WITH(world::checkKeyRanges(toyKeys(), toy, "toy"),
                    "toy.angle_deg: out of range (180)");
  toy = {};
  toy.inner.weight = std::nan("");
  CHECK_THROWS_WITH(world::checkKeyRanges(toyKeys(), toy, "toy"),
                    "toy.inner.weight: out of range (nan)");
  // The bounds of an angle range hold exactly in radians.
  toy = {};
  toy.angle = 90 * world::kRadiansPerDegree;
  CHECK_NOTHROW(world::checkKeyRanges(toyKeys(), toy, "toy"));
  CHECK_THROWS_WITH(world::checkRange("a.b", 5.0, world::Range::below(5)), "a.b: out of range (5)");
}

TEST_CASE("ranges print and contain as written") {
  using world::Range;
  CHECK(Range::closed(0, 1).str() == "[0, 1]");
  CHECK(Range::openClosed(0, 360).str() == "(0, 360]");
  CHECK(Range::closedOpen(1, 1e8).str() == "[1, 100000000)");
  CHECK(Range::closed(0.001, 2.5).str() == "[0.001, 2.5]");
  CHECK(Range::above(0).str() == "> 0");
  CHECK(Range::atLeast(0).str() == ">= 0");
  CHECK(Range::below(1).str() == "< 1");
  CHECK(Range::any().str() == "any");
  CHECK(Range::open(0, 1).contains(0.5));
  CHECK_FALSE(Range::open(0, 1).contains(0));
  CHECK(Range::closed(0, 1).contains(1));
  CHECK_FALSE(Range::any().contains(std::numeric_limits<double>::infinity()));
  CHECK(Range::any().contains(-1e300));
}

TEST_CASE("key descriptions give the full path, type, range, unit and the struct's default") {
  const auto keys = world::describeKeys(toyKeys(), "toy");
  REQUIRE(keys.size() == 6);
  CHECK(keys[0].path == "toy.length");
  CHECK(keys[0].type == "number");
  CHECK(keys[0].range == "(0, 10]");
  CHECK(keys[0].unit == "m");
  CHECK(keys[0].default_value == "1.5");
  CHECK(keys[0].doc == "a length");
  CHECK(keys[1].type == "angle");
  CHECK(keys[1].default_value == "90");
  CHECK(keys[2].type == "count");
  CHECK(keys[2].default_value == "3");
  CHECK(keys[3].type == "flag");
  CHECK(keys[3].range.empty());
  CHECK(keys[3].default_value == "true");
  CHECK(keys[4].type == "slow | fast");
  CHECK(keys[4].default_value == "slow");
  CHECK(keys[5].path == "toy.inner.weight");
  CHECK(keys[5].range == ">= 0");
  Toy other;
  other.mode = Mode::Fast;
  CHECK(world::describeKeys(toyKeys(), "", other)[4].default_value == "fast");
  CHECK(world::describeKeys(toyKeys(), "", other)[4].path == "mode");
}

TEST_CASE("keysUnder keeps the keys of the named sections") {
  const auto inner = world::keysUnder(toyKeys(), {"inner"});
  REQUIRE(inner.size() == 1);
  CHECK(inner[0].name == "inner.weight");
}
