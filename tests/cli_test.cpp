// End-to-end tests of the `ugvmav` command: exit codes, messages, outputs.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "tests/test_support.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kSource = UGVMAV_SOURCE_DIR;

using Result = test_support::CommandResult;
using test_support::readFile;
using test_support::TemporaryDirectory;

// Runs `ugvmav ARGS` (ARGS is shell text) from the source directory.
Result ugvmav(const std::string& arguments) { return test_support::ugvmav(arguments); }

std::string firstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

std::vector<fs::path> filesIn(const fs::path& directory) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(directory)) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

TEST_CASE("every shipped scene checks clean and reports its areas as JSON") {
  for (const fs::path& scene : filesIn(kSource / "assets/scenes")) {
    DYNAMIC_SECTION(scene.filename().string()) {
      const Result result = ugvmav("check --json " + fs::relative(scene, kSource).string());
      INFO(result.err);
      REQUIRE(result.exit_code == 0);
      const nlohmann::json summary = nlohmann::json::parse(result.out);
      CHECK(summary["area_F_m2"].get<double>() > 50.0);
      CHECK(summary["area_A_m2"].get<double>() > 1.0);
      CHECK(summary["robots"].size() >= 4);
      CHECK(summary["objects"].is_array());
      const nlohmann::json size = summary["size_m"];
      CHECK(std::max(size[0].get<double>(), size[1].get<double>()) >= 15.0);
      CHECK(std::max(size[0].get<double>(), size[1].get<double>()) <= 40.0);
    }
  }
}

TEST_CASE("check prints a one-paragraph summary") {
  const Result result = ugvmav("check assets/scenes/office_1.yaml");
  REQUIRE(result.exit_code == 0);
  CHECK(std::count(result.out.begin(), result.out.end(), '\n') == 1);
  CHECK_THAT(result.out, Catch::StartsWith("office_1: a 20 m x 14 m world"));
  CHECK_THAT(result.out, Catch::Contains("free floor F"));
  CHECK_THAT(result.out, Catch::Contains("elevated area A"));
}

// Each fixture in tests/scenes/bad/ says what it must produce in a comment:
//   # expect: LINE: text the first error line contains
//   # expect-errors: N      (optional: how many error lines)
TEST_CASE("each bad scene gives its FILE:LINE: error and exit code 2") {
  const std::vector<fs::path> fixtures = filesIn(kSource / "tests/scenes/bad");
  REQUIRE(fixtures.size() >= 18);
  for (const fs::path& fixture : fixtures) {
    DYNAMIC_SECTION(fixture.filename().string()) {
      const std::string text = readFile(fixture);
      std::smatch match;
      REQUIRE(std::regex_search(text, match, std::regex("# expect: ([0-9]+): ([^\n]*)")));
      const std::string line = match[1], fragment = match[2];
      const std::string relative = fs::relative(fixture, kSource).string();
      const Result result = ugvmav("check " + relative);
      INFO(result.err);
      CHECK(result.exit_code == 2);
      CHECK(result.out.empty());
      CHECK_THAT(firstLine(result.err), Catch::StartsWith(relative + ":" + line + ": "));
      CHECK_THAT(firstLine(result.err), Catch::Contains(fragment));
      if (std::regex_search(text, match, std::regex("# expect-errors: ([0-9]+)"))) {
        CHECK(std::count(result.err.begin(), result.err.end(), '\n') == std::stoi(match[1]));
      }
      // Every line is FILE:LINE: message.
      std::istringstream lines(result.err);
      for (std::string error_line; std::getline(lines, error_line);) {
        CHECK(std::regex_match(
            error_line,
            std::regex(std::regex_replace(relative, std::regex("[.]"), "\\.") + ":[0-9]+: .+")));
      }
    }
  }
}

TEST_CASE("topdown writes a PNG and nothing on bad input") {
  TemporaryDirectory directory;
  const fs::path picture = directory.path / "office_1.png";
  Result result = ugvmav("topdown assets/scenes/office_1.yaml --out '" + picture.string() + "'");
  INFO(result.err);
  REQUIRE(result.exit_code == 0);
  const std::string png = readFile(picture);
  REQUIRE(png.size() > 1000);
  CHECK(png.substr(0, 8) == "\x89PNG\r\n\x1a\n");
  // A bad scene leaves the existing picture as it was and writes nothing else.
  result = ugvmav("topdown tests/scenes/bad/unknown_key.yaml --out '" + picture.string() + "'");
  CHECK(result.exit_code == 2);
  CHECK(readFile(picture) == png);
  CHECK(std::distance(fs::directory_iterator(directory.path), fs::directory_iterator()) == 1);
  result = ugvmav("topdown assets/scenes/office_1.yaml --out '" +
                  (directory.path / "none/x.png").string() + "'");
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.err, Catch::Contains("--out: directory"));
  result = ugvmav("topdown assets/scenes/office_1.yaml --out '" +
                  (directory.path / "x.jpg").string() + "'");
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.err, Catch::Contains("--out"));
  for (const char* bad_resolution : {"0", "-1", "nan", "inf", "abc", "2"}) {
    result = ugvmav("topdown assets/scenes/office_1.yaml --res " + std::string(bad_resolution) +
                    " --out '" + (directory.path / "y.png").string() + "'");
    INFO(bad_resolution);
    CHECK(result.exit_code == 2);
    CHECK_THAT(result.err, Catch::Contains("--res"));
  }
  CHECK(std::distance(fs::directory_iterator(directory.path), fs::directory_iterator()) == 1);
}

TEST_CASE("a --res too fine for the world is refused before allocating the grid") {
  TemporaryDirectory directory;
  const fs::path scene = directory.path / "wide.yaml";
  std::ofstream(scene) << "name: wide\nworld: {size: [390, 390]}\n"
                          "robots: [{name: u, type: ugv, pose: [1, 1, 0]}]\n";
  Result result = ugvmav("check '" + scene.string() + "' --res 0.005");
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.err, Catch::StartsWith("ugvmav: --res: a 390 m x 390 m grid at 0.005 m"));
  result = ugvmav("topdown '" + scene.string() + "' --res 0.005 --out '" +
                  (directory.path / "w.png").string() + "'");
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.err, Catch::Contains("--res: a 390 m x 390 m grid at 0.005 m"));
  CHECK_FALSE(fs::exists(directory.path / "w.png"));
}

TEST_CASE("command-line mistakes exit 2 naming the option, help exits 0") {
  Result result = ugvmav("check assets/scenes/office_1.yaml --jsn");
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.err, Catch::Contains("--jsn"));
  result = ugvmav("");
  CHECK(result.exit_code == 2);
  result = ugvmav("fly");
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.err, Catch::Contains("fly"));
  result = ugvmav("check");
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.err, Catch::Contains("scene"));
  result = ugvmav("check missing.yaml");
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.err, Catch::StartsWith("missing.yaml:1: cannot read the scene file"));
  for (const char* command : {"--help", "check --help", "topdown --help", "run --help"}) {
    result = ugvmav(command);
    INFO(command);
    CHECK(result.exit_code == 0);
    CHECK_THAT(result.out, Catch::Contains("Usage"));
  }
  result = ugvmav("topdown --help");
  CHECK_THAT(result.out, Catch::Contains("--out"));
  // fuse-desks refuses an object that is not a desk and a height out of range, before flying.
  result = ugvmav("fuse-desks assets/scenes/office_1.yaml --desk 5 --json /tmp/never.json");
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.err, Catch::Contains("--desk: object 5"));
  CHECK_FALSE(std::filesystem::exists("/tmp/never.json"));
  result = ugvmav("fuse-desks assets/scenes/office_1.yaml --height 0.5");
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.err, Catch::Contains("--height"));
}

TEST_CASE("sense prints one measurement of each sensor") {
  const std::string scene = "sense assets/scenes/office_1.yaml ";
  Result result = ugvmav(scene + "--robot ugv1 --sensor lrf --noise off");
  INFO(result.err);
  REQUIRE(result.exit_code == 0);
  nlohmann::json lrf = nlohmann::json::parse(result.out);
  CHECK(lrf["ranges"].size() == 361);
  CHECK(lrf["angle_min"].get<double>() == Approx(-M_PI / 2));
  CHECK(lrf["angle_increment"].get<double>() == Approx(M_PI / 360));
  CHECK(lrf["range_max"].get<double>() == 8.0);
  // ugv1 starts at (1, 6.7) facing east: the first beam looks south to the corridor wall at y
  // = 6.05.
  CHECK(lrf["ranges"][0].get<double>() == Approx(0.65).margin(1e-3));
  CHECK(lrf["sensor_pose_world"][2].get<double>() == Approx(0.30));
  CHECK(lrf["stamp_s"].get<double>() == 0.0);
  // Both backends give the same exact scan.
  const nlohmann::json bullet = nlohmann::json::parse(
      ugvmav(scene + "--robot ugv1 --sensor lrf --noise off --raycaster bullet").out);
  for (std::size_t i = 0; i < 361; ++i) {
    CHECK(bullet["ranges"][i].get<double>() == Approx(lrf["ranges"][i].get<double>()).margin(1e-3));
  }

  result = ugvmav(scene + "--robot mav1 --sensor sonar");
  REQUIRE(result.exit_code == 0);
  const nlohmann::json sonar = nlohmann::json::parse(result.out);
  CHECK(sonar["ranges"].size() == 8);
  CHECK(sonar["angles"].size() == 8);
  CHECK(sonar["sensor_pose_world"][2].get<double>() == Approx(1.5));

  // Over the desk at (1.6, 1.4), 0.75 m high: points on its top and on the floor.
  result = ugvmav(scene + "--robot mav1 --sensor depth --noise off --pose 1.6,1.4,0");
  REQUIRE(result.exit_code == 0);
  const nlohmann::json depth = nlohmann::json::parse(result.out);
  CHECK(depth["frame"] == "world");
  int on_desk = 0;
  for (const auto& point : depth["points"])
    on_desk += std::abs(point[2].get<double>() - 0.75) < 1e-3;
  CHECK(on_desk > 1000);

  result = ugvmav(scene + "--robot ugv1 --sensor marker --noise off");
  REQUIRE(result.exit_code == 0);
  const nlohmann::json marker = nlohmann::json::parse(result.out);
  CHECK(marker["detected"] == true);  // mav1 hovers 0.7 m north of ugv1
  CHECK(marker["id"] == 0);
  CHECK(marker["quaternion"].size() == 4);
  CHECK(marker["position"].size() == 3);

  result = ugvmav(scene + "--robot ugv1 --sensor lrf --format csv");
  REQUIRE(result.exit_code == 0);
  CHECK_THAT(result.out, Catch::StartsWith("angle,range\n"));
  CHECK(std::count(result.out.begin(), result.out.end(), '\n') == 362);
}

TEST_CASE("sense is deterministic for a seed, and rejects bad options") {
  const std::string scene = "sense assets/scenes/office_1.yaml --robot ugv1 --sensor lrf";
  CHECK(ugvmav(scene).out == ugvmav(scene).out);
  CHECK(ugvmav(scene).out != ugvmav(scene + " --seed 99").out);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"sense assets/scenes/office_1.yaml --robot ugv1 --sensor radar", "--sensor"},
      {"sense assets/scenes/office_1.yaml --robot ugv9 --sensor lrf", "--robot"},
      {"sense assets/scenes/office_1.yaml --robot mav1 --sensor lrf", "--sensor"},
      {"sense assets/scenes/office_1.yaml --robot ugv1 --sensor lrf --noise maybe", "--noise"},
      {"sense assets/scenes/office_1.yaml --robot ugv1 --sensor lrf --pose 1,2", "--pose"},
      {"sense assets/scenes/office_1.yaml --robot ugv1 --sensor lrf --format xml", "--format"},
      {"sense assets/scenes/office_1.yaml --robot ugv1 --sensor lrf --raycaster optix",
       "--raycaster"},
      {"sense assets/scenes/office_1.yaml --robot ugv1 --sensor marker --target ugv2", "--target"},
  };
  for (const auto& [arguments, option] : bad) {
    const Result result = ugvmav(arguments);
    INFO(arguments);
    CHECK(result.exit_code == 2);
    CHECK(result.out.empty());
    CHECK_THAT(result.err, Catch::Contains(option));
  }
}

TEST_CASE("bench rays prints both backends' figures and their ratio") {
  const Result result = ugvmav("bench rays assets/scenes/office_1.yaml --seconds 0.5 --json");
  INFO(result.err);
  REQUIRE(result.exit_code == 0);
  const nlohmann::json figures = nlohmann::json::parse(result.out);
  CHECK(figures["bullet"]["mrays_per_s_1core"].get<double>() > 0.0);
  CHECK(figures["bullet"]["mrays_per_s_all"].get<double>() > 0.0);
  CHECK(figures["embree"]["mrays_per_s_1core"].get<double>() > 0.0);
  CHECK(figures["ratio_embree_over_bullet_1core"].get<double>() > 0.0);
  CHECK(ugvmav("bench rays assets/scenes/office_1.yaml --seconds 0").exit_code == 2);
  CHECK(ugvmav("bench").exit_code == 2);
}

TEST_CASE("map writes the maps, the cloud, the frontiers and a picture") {
  TemporaryDirectory directory;
  const fs::path out = directory.path / "maps";
  const std::string scans =
      " --scan-from ugv1@3.6,5.0,-90 --scan-from ugv1@3.6,5.0,180 --scan-from ugv1@4.5,2.5,-90"
      " --scan-from mav1@3.6,5.0,0 --scan-from mav1@4.5,2.5,0 --scan-from mav1@1.3,3.6,0";
  Result result =
      ugvmav("map assets/scenes/office_1.yaml" + scans + " --out '" + out.string() + "'");
  INFO(result.err);
  REQUIRE(result.exit_code == 0);
  CHECK_THAT(result.out, Catch::Contains("frontiers:"));
  for (const char* name : {"map.pgm", "map.yaml", "aerial.pcd", "frontiers.json", "map.png"})
    CHECK(fs::file_size(out / name) > 50);
  CHECK(readFile(out / "map.png").substr(0, 8) == "\x89PNG\r\n\x1a\n");
  CHECK(readFile(out / "map.pgm").substr(0, 2) == "P5");
  CHECK_THAT(readFile(out / "map.yaml"), Catch::Contains("image: map.pgm"));
  CHECK_THAT(readFile(out / "aerial.pcd"), Catch::Contains("FIELDS x y z"));
  const nlohmann::json frontiers = nlohmann::json::parse(readFile(out / "frontiers.json"));
  std::map<std::string, int> kinds;
  for (const auto& frontier : frontiers) {
    kinds[frontier["kind"].get<std::string>()] += 1;
    CHECK(frontier["gain"].get<double>() > 0.0);
    CHECK(std::abs(frontier["yaw"].get<double>()) <= M_PI + 1e-9);
  }
  CHECK(kinds["ugv"] > 0);
  CHECK(kinds["passive_mav"] > 0);
  CHECK(kinds["mav"] > 0);
  CHECK(kinds.size() == 3);
  // The same command gives the same files.
  const fs::path again = directory.path / "again";
  REQUIRE(ugvmav("map assets/scenes/office_1.yaml" + scans + " --out '" + again.string() + "'")
              .exit_code == 0);
  for (const char* name : {"map.pgm", "aerial.pcd", "frontiers.json", "map.png"})
    CHECK(readFile(out / name) == readFile(again / name));
}

TEST_CASE("map rejects bad options and writes nothing") {
  TemporaryDirectory directory;
  const std::string out = " --out '" + (directory.path / "m").string() + "'";
  const std::string office = "map assets/scenes/office_1.yaml";
  std::ofstream(directory.path / "file") << "x";
  const std::vector<std::pair<std::string, std::string>> bad = {
      {office + " --scan-from ugv1-3,3,0" + out, "--scan-from"},
      {office + " --scan-from ugv9@3,3,0" + out, "--scan-from: 'ugv9'"},
      {office + " --scan-from ugv1@3,3" + out, "--scan-from"},
      {office + " --scan-from ugv1@3,x,0" + out, "--scan-from"},
      {office + " --scan-from ugv1@30,3,0" + out, "outside the world"},
      {office + " --scan-from mav1@3,3,0,-1" + out, "--scan-from"},
      {office + " --scan-from ugv1@3,3,0 --noise loud" + out, "--noise"},
      {office + " --scan-from ugv1@3,3,0 --raycaster optix" + out, "--raycaster"},
      {office + " --scan-from ugv1@3,3,0 --out '" + (directory.path / "file").string() + "'",
       "--out"},
      {office + out, "--scan-from"},
      {"map tests/scenes/bad/unknown_key.yaml --scan-from ugv1@3,3,0" + out, "unknown_key.yaml:"},
  };
  for (const auto& [arguments, message] : bad) {
    const Result result = ugvmav(arguments);
    INFO(arguments << "\n" << result.err);
    CHECK(result.exit_code == 2);
    CHECK(result.out.empty());
    CHECK_THAT(result.err, Catch::Contains(message));
  }
  CHECK(std::distance(fs::directory_iterator(directory.path), fs::directory_iterator()) == 1);
}

TEST_CASE("bench startup times each start against the process floor and names the libraries") {
  const Result result = ugvmav("bench startup assets/scenes/office_1.yaml --repeats 1 --json");
  INFO(result.err);
  REQUIRE(result.exit_code == 0);
  const nlohmann::json figures = nlohmann::json::parse(result.out);
  REQUIRE(figures["cases"].size() == 4);
  for (const nlohmann::json& start : figures["cases"]) {
    CHECK(start["wall_s"].get<double>() > 0.0);
    CHECK(start["ratio_to_goal"].get<double>() > 0.0);
  }
  // The start loads only what every command needs: not OpenCV's codecs or video I/O, not VTK.
  CHECK(figures["shared_libraries"].get<int>() > 10);
  CHECK(figures["shared_libraries"].get<int>() < 100);
  CHECK(figures["run_setup_in_process_s"].get<double>() > 0.0);
  CHECK(ugvmav("bench startup assets/scenes/office_1.yaml --repeats 0").exit_code == 2);
  CHECK(ugvmav("bench startup no_such_scene.yaml --repeats 1").exit_code == 2);
}

TEST_CASE("bench mapping prints the update and frontier times and the ratio to its baseline") {
  const Result result =
      ugvmav("bench mapping assets/scenes/office_1.yaml --iterations 2 --no-synthetic --json");
  INFO(result.err);
  REQUIRE(result.exit_code == 0);
  const nlohmann::json figures = nlohmann::json::parse(result.out);
  REQUIRE(figures.size() == 1);
  CHECK(figures[0]["scene"] == "office_1");
  for (const char* key :
       {"scan_update_ms", "sweep_update_ms", "ugv_frontiers_ms", "ugv_frontiers_baseline_ms",
        "ugv_detection_ms", "aerial_frontiers_ms", "ugv_ratio_baseline_over_incremental"}) {
    INFO(key);
    CHECK(figures[0][key].get<double>() > 0.0);
  }
  CHECK(figures[0]["candidates"].get<int>() > 0);
  CHECK(ugvmav("bench mapping --iterations 0").exit_code == 2);
}

TEST_CASE("allocate solves an instance file with each allocator and writes the LP model") {
  TemporaryDirectory directory;
  const fs::path lp = directory.path / "model.lp";
  const Result ip =
      ugvmav("allocate tests/instances/small.json --allocator ip --lp '" + lp.string() + "'");
  INFO(ip.err);
  REQUIRE(ip.exit_code == 0);
  const nlohmann::json solved = nlohmann::json::parse(ip.out);
  CHECK(solved["status"] == "optimal");
  REQUIRE(solved["assignment"].size() == 4);
  CHECK(solved["assignment"][2]["action"] == "become_passive");
  CHECK(solved["assignment"][3]["action"] == "become_active");
  CHECK(solved["assignment"][3]["helper"] == "ugv2");
  const std::string model = readFile(lp);
  CHECK_THAT(model, Catch::Contains("Maximize"));
  CHECK_THAT(model, Catch::Contains("Generals"));  // GLPK writes binaries as 0-1 bounded integers
  CHECK_THAT(model, Catch::Contains("active_visible_t"));
  const Result brute = ugvmav("allocate tests/instances/small.json --allocator brute");
  REQUIRE(brute.exit_code == 0);
  CHECK(nlohmann::json::parse(brute.out)["objective"].get<double>() ==
        Approx(solved["objective"].get<double>()));
  const Result greedy = ugvmav("allocate tests/instances/small.json --allocator greedy");
  REQUIRE(greedy.exit_code == 0);
  CHECK(nlohmann::json::parse(greedy.out)["objective"].get<double>() <=
        solved["objective"].get<double>() + 1e-9);
  CHECK(nlohmann::json::parse(greedy.out)["status"] == "greedy");
  // Routes: every agent sent somewhere has a route that starts at its target.
  const Result routes = ugvmav("allocate tests/instances/small.json --allocator routes");
  REQUIRE(routes.exit_code == 0);
  const nlohmann::json routed = nlohmann::json::parse(routes.out);
  CHECK(routed["status"] == "optimal");
  int sent = 0;
  for (const auto& entry : routed["assignment"]) {
    if (entry["action"] == "stay" || entry["target"].is_null()) continue;
    ++sent;
    REQUIRE(entry.contains("route"));
    CHECK(entry["route"][0] == entry["target"]);
  }
  CHECK(sent > 0);
  CHECK_FALSE(nlohmann::json::parse(greedy.out)["assignment"][0].contains("route"));
  const Result unknown = ugvmav("allocate tests/instances/small.json --allocator tours");
  CHECK(unknown.exit_code == 2);
  CHECK_THAT(unknown.err, Catch::Contains("ip, greedy, routes or brute"));
  // A small join gain: mav1 maps the target ugv1 will see it at instead of joining ugv1.
  nlohmann::json instance = nlohmann::json::parse(readFile("tests/instances/small.json"));
  instance["join_gain"] = 0.001;
  const fs::path small_gain = directory.path / "small_gain.json";
  std::ofstream(small_gain) << instance.dump();
  const Result mapping = ugvmav("allocate '" + small_gain.string() + "' --allocator ip");
  REQUIRE(mapping.exit_code == 0);
  const nlohmann::json chosen = nlohmann::json::parse(mapping.out);
  CHECK(chosen["assignment"][2]["action"] == "goto");
  CHECK(chosen["assignment"][2]["target"] == 3);
}

TEST_CASE("allocate rejects bad instance files and options with one message") {
  TemporaryDirectory directory;
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"allocate tests/instances/bad/syntax.json", "syntax.json:4: not valid JSON"},
      {"allocate tests/instances/bad/role.json", "role.json: agents[0].role: must be"},
      {"allocate tests/instances/bad/rows.json", "rows.json: distance[0]: must have one value"},
      {"allocate tests/instances/bad/key.json", "key.json: gains: unknown key"},
      {"allocate tests/instances/bad/ff.json", "ff.json: ff[0][1]: index 5 out of range"},
      {"allocate tests/instances/bad/partner.json", "partner.json: agent 0 (m): a passive MAV"},
      {"allocate tests/instances/bad/join_gain.json", "join_gain.json: join_gain: must lie in"},
      {"allocate tests/instances/none.json", "none.json: cannot read"},
      {"allocate tests/instances/small.json --allocator lp", "--allocator"},
      {"allocate tests/instances/small.json --node-limit -1", "--node-limit"},
      {"allocate tests/instances/small.json --lp '" + (directory.path / "no/x.lp").string() + "'",
       "--lp: directory"},
  };
  for (const auto& [arguments, message] : bad) {
    const Result result = ugvmav(arguments);
    INFO(arguments << "\n" << result.err);
    CHECK(result.exit_code == 2);
    CHECK(result.out.empty());
    CHECK_THAT(result.err, Catch::Contains(message));
    CHECK(std::count(result.err.begin(), result.err.end(), '\n') == 1);
  }
  CHECK(fs::is_empty(directory.path));
}

TEST_CASE("adding a robot or changing another robot's sensors leaves a sensor's noise as it was") {
  TemporaryDirectory directory;
  const std::string office = readFile(kSource / "assets/scenes/office_1.yaml");
  // A fourth pair in the lab, out of ugv1's sight, and noisier LRF settings for ugv2.
  std::string extended = office;
  extended.replace(extended.find("robots:\n"), 8,
                   "robots:\n  - {name: ugv4, type: ugv, pose: [18.5, 9.3, 0]}\n"
                   "  - {name: mav4, type: mav, pose: [18.5, 8.7, 0], partner: ugv4}\n");
  extended += "sensors:\n  robots:\n    ugv2:\n      lrf: {noise: {stddev: 0.05}}\n";
  const fs::path scene = directory.path / "office_1.yaml";
  std::ofstream(scene) << extended;
  const std::string arguments = " --robot ugv1 --sensor lrf --format csv";
  const Result original = ugvmav("sense assets/scenes/office_1.yaml" + arguments);
  const Result changed = ugvmav("sense '" + scene.string() + "'" + arguments);
  INFO(changed.err);
  REQUIRE(changed.exit_code == 0);
  CHECK(changed.out == original.out);
  CHECK(ugvmav("sense '" + scene.string() + "' --robot ugv2 --sensor lrf --format csv").out !=
        ugvmav("sense assets/scenes/office_1.yaml --robot ugv2 --sensor lrf --format csv").out);
}

TEST_CASE("drive takes a UGV to its goal through a doorway and reports the drive") {
  TemporaryDirectory directory;
  const fs::path trajectory = directory.path / "traj.csv";
  Result result =
      ugvmav("drive assets/scenes/office_1.yaml --robot ugv3 --via 3.6,6.8 --to 3.6,2.5 --out '" +
             trajectory.string() + "'");
  INFO(result.err);
  REQUIRE(result.exit_code == 0);
  const nlohmann::json drive = nlohmann::json::parse(result.out);
  CHECK(drive["arrived"] == true);
  CHECK(drive["collisions"] == 0);
  CHECK(drive["time_s"].get<double>() > 0.0);
  CHECK(drive["distance_m"].get<double>() == Approx(0.2 + 4.3).epsilon(0.1));
  REQUIRE(drive["final_pose"].size() == 4);
  CHECK(drive["final_pose"][1].get<double>() == Approx(2.5).margin(0.1));
  const std::string csv = readFile(trajectory);
  CHECK_THAT(csv, Catch::StartsWith("time_s,x,y,z,yaw\n"));
  CHECK(std::count(csv.begin(), csv.end(), '\n') > 50);
  // Into the robot next in line: a collision, and it stops.
  const nlohmann::json bump =
      nlohmann::json::parse(ugvmav("drive assets/scenes/office_1.yaml --robot ugv1 --to 8,7").out);
  CHECK(bump["arrived"] == false);
  CHECK(bump["collisions"] == 1);
  CHECK(bump["collision_events"][0]["with"] == "ugv2");
  // Bad input.
  result = ugvmav("drive assets/scenes/office_1.yaml --robot ugv3 --to 30,7");
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.err, Catch::Contains("--to: goal (30,7) is outside the world"));
  CHECK(ugvmav("drive assets/scenes/office_1.yaml --robot ugv3 --to 3,x").exit_code == 2);
  CHECK(ugvmav("drive assets/scenes/office_1.yaml --robot ugv9 --to 3,7").exit_code == 2);
  // A MAV takes off and flies down the corridor over the UGVs.
  result = ugvmav("drive assets/scenes/office_1.yaml --robot mav1 --to 8,7");
  INFO(result.err);
  REQUIRE(result.exit_code == 0);
  const nlohmann::json flight = nlohmann::json::parse(result.out);
  CHECK(flight["arrived"] == true);
  CHECK(flight["collisions"] == 0);
  CHECK(flight["final_pose"][2].get<double>() == Approx(1.5).margin(0.15));
  CHECK(ugvmav("drive assets/scenes/office_1.yaml --robot mav1 --to 8,7,9").exit_code == 2);
}

TEST_CASE("ugvmav keys lists every settable key, and docs/ holds its tables unchanged") {
  const Result text = ugvmav("keys");
  REQUIRE(text.exit_code == 0);
  for (const std::string key :
       {"sensors.noise", "sensors.lrf.beams", "sensors.kinect.noise.exposure", "planner.replan",
        "planner.ip.node_limit", "robots.mav.pose_drift", "robots.ugv.max_speed",
        "robots.follower.lookahead"}) {
    INFO(key);
    CHECK(text.out.find("\n" + key + " ") != std::string::npos);
  }
  const Result markdown = ugvmav("keys --markdown");
  REQUIRE(markdown.exit_code == 0);
  std::string docs;
  for (const auto& entry : fs::directory_iterator(kSource / "docs"))
    if (entry.path().extension() == ".md") docs += readFile(entry.path());
  // Every generated table, marker comments included, stands in docs/ exactly as printed. (Found
  // by plain search: std::regex's lazy repeat over a whole table recurses once per character and
  // overflowed the stack under AddressSanitizer.)
  const std::string& out = markdown.out;
  const std::string opening = "<!-- keys:";
  int tables = 0;
  for (std::size_t begin = out.find(opening); begin != std::string::npos;) {
    const std::size_t close = out.find(" -->", begin);
    REQUIRE(close != std::string::npos);
    const std::string marker = out.substr(begin + opening.size(), close - begin - opening.size());
    const std::string suffix = " begin";
    if (marker.size() <= suffix.size() ||
        marker.compare(marker.size() - suffix.size(), suffix.size(), suffix) != 0) {
      begin = out.find(opening, close);
      continue;
    }
    const std::string name = marker.substr(0, marker.size() - suffix.size());
    const std::string ending = opening + name + " end -->";
    const std::size_t stop = out.find(ending, close);
    REQUIRE(stop != std::string::npos);
    INFO(name << ": regenerate with: build/tools/ugvmav keys --update-docs docs/");
    CHECK(docs.find(out.substr(begin, stop + ending.size() - begin)) != std::string::npos);
    ++tables;
    begin = out.find(opening, stop + ending.size());
  }
  CHECK(tables == 10);
  CHECK(ugvmav("keys --update-docs no/such/dir").exit_code == 2);
}
