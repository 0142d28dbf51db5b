// End-to-end tests of the camera commands: `ugvmav render`, `ugvmav run --record-camera`,
// `ugvmav bench render`; their files, their bad input, a machine where EGL finds nothing.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/test_support.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kSource = UGVMAV_SOURCE_DIR;
const std::string kOffice = "assets/scenes/office_1.yaml";

using test_support::readFile;
using test_support::TemporaryDirectory;

// Runs `[ENV] ugvmav ARGS` from the source directory; returns the exit code, stdout and stderr.
int ugvmav(const std::string& arguments, std::string* out = nullptr, std::string* err = nullptr,
           const std::string& environment = "") {
  const test_support::CommandResult result = test_support::ugvmav(arguments, environment);
  if (out) *out = result.out;
  if (err) *err = result.err;
  return result.exit_code;
}

nlohmann::json jsonOf(const fs::path& file) { return nlohmann::json::parse(readFile(file)); }

}  // namespace

TEST_CASE("ugvmav render writes numbered rgb, 16-bit depth and camera_info files", "[render]") {
  TemporaryDirectory temporary;
  const fs::path out = temporary.path / "frames";
  std::string err;
  REQUIRE(ugvmav("render " + kOffice +
                     " --robot mav1 --pose 6,5,30,1.5 --frames 3 --rate 5 --out " + out.string(),
                 nullptr, &err) == 0);
  CHECK(err.find("rendering on") != std::string::npos);  // the device is logged
  for (int i = 0; i < 3; ++i) {
    const std::string n = "000" + std::to_string(i);
    const cv::Mat rgb = cv::imread((out / ("rgb_" + n + ".png")).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat depth =
        cv::imread((out / ("depth_" + n + ".png")).string(), cv::IMREAD_UNCHANGED);
    REQUIRE(!rgb.empty());
    REQUIRE(!depth.empty());
    CHECK(rgb.type() == CV_8UC3);
    CHECK(rgb.cols == 640);
    CHECK(rgb.rows == 480);
    CHECK(depth.type() == CV_16UC1);
    double lowest = 0, highest = 0;
    cv::minMaxLoc(depth, &lowest, &highest);
    CHECK(highest > 500);  // walls metres away, in mm
    const nlohmann::json info = jsonOf(out / ("camera_info_" + n + ".json"));
    CHECK(info["frame"] == i);
    CHECK(info["stamp_s"].get<double>() == Approx(0.2 * i));
    CHECK(info["width"] == 640);
    CHECK(info["K"].size() == 9u);
    CHECK(info["fx"].get<double>() == Approx(320.0 / std::tan(35.0 * M_PI / 180)));
    CHECK(info["robot"] == "mav1");
    CHECK(info["camera"] == "front");
    // T_W_C: the camera 0.1 m ahead of the body at (6, 5, 1.5) yawed 30 degrees, looking along it.
    CHECK(info["T_W_C"][0][3].get<double>() == Approx(6.0 + 0.1 * std::cos(M_PI / 6)));
    CHECK(info["T_W_C"][1][3].get<double>() == Approx(5.0 + 0.1 * std::sin(M_PI / 6)));
    CHECK(info["T_W_C"][2][3].get<double>() == Approx(1.5));
    CHECK(info["T_W_C"][0][2].get<double>() == Approx(std::cos(M_PI / 6)));
  }
  CHECK(!fs::exists(out / "rgb_0003.png"));
  // Noise: the frames differ; without it they are identical.
  CHECK(readFile(out / "rgb_0000.png") != readFile(out / "rgb_0001.png"));
  const fs::path clean = temporary.path / "clean";
  REQUIRE(ugvmav("render " + kOffice + " --robot mav1 --camera down --noise off --frames 2 --out " +
                 clean.string() + " --quiet") == 0);
  CHECK(readFile(clean / "rgb_0000.png") == readFile(clean / "rgb_0001.png"));
  CHECK(cv::imread((clean / "rgb_0000.png").string()).cols == 320);
  REQUIRE(ugvmav("render " + kOffice + " --robot ugv1 --out " + (temporary.path / "k").string() +
                 " --quiet") == 0);
  CHECK(jsonOf(temporary.path / "k" / "camera_info_0000.json")["camera"] == "kinect");
}

TEST_CASE("ugvmav render: bad input is one message, exit 2, nothing written", "[render]") {
  TemporaryDirectory temporary;
  const fs::path out = temporary.path / "never";
  const std::string base = "render " + kOffice + " --out " + out.string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {" --robot mav1 --camera kinect", "--camera: a mav has no kinect camera"},
      {" --robot ugv1 --camera front", "--camera: a ugv has no front camera"},
      {" --robot mav1 --camera rear", "--camera: must be front, down or kinect (rear)"},
      {" --robot nobody", "--robot: 'nobody' is not a robot of"},
      {" --robot mav1 --frames 0", "--frames: must be 1 to 100000 (0)"},
      {" --robot mav1 --rate -2", "--rate: must be a positive number of Hz"},
      {" --robot mav1 --pose 1,2", "--pose: must be"},
      {" --robot mav1 --noise maybe", "--noise: must be on or off (maybe)"},
      {" --robot mav1 --egl-device 99", "--egl-device: EGL device 99 does not exist"},
      {" --robot mav1 --set sensors.camera_front.width=0",
       "sensors.camera_front.width: must lie in [1, 8192] (0)"},
  };
  for (const auto& [arguments, message] : cases) {
    std::string err;
    INFO(arguments);
    CHECK(ugvmav(base + arguments, nullptr, &err) == 2);
    CHECK(err.find(message) != std::string::npos);
    CHECK(std::count(err.begin(), err.end(), '\n') == 1);
    CHECK(!fs::exists(out));
  }
  std::string err;
  CHECK(ugvmav(base + " --robot mav1", nullptr, &err, "UGVMAV_EGL_DEVICE=first") == 2);
  CHECK(err.find("UGVMAV_EGL_DEVICE: must be a device index") != std::string::npos);
  CHECK(ugvmav(base + " --robot mav1", nullptr, &err, "UGVMAV_EGL_DEVICE=42") == 2);
  CHECK(err.find("UGVMAV_EGL_DEVICE: EGL device 42 does not exist") != std::string::npos);
  CHECK(!fs::exists(out));
}

TEST_CASE("with no EGL driver to be found: exit 1, what was tried, no crash, nothing written",
          "[render]") {
  TemporaryDirectory temporary;
  const fs::path out = temporary.path / "never";
  std::string err;
  // glvnd's libEGL loads the vendor libraries its JSON files name: point it at none.
  const std::string no_vendor = "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent/egl_vendor.json";
  CHECK(ugvmav("render " + kOffice + " --robot mav1 --out " + out.string(), nullptr, &err,
               no_vendor) == 1);
  CHECK(err.find("no EGL display with an OpenGL 3.3 core context could be made") !=
        std::string::npos);
  CHECK(err.find("tried") != std::string::npos);
  CHECK(!fs::exists(out));
  CHECK(ugvmav("run " + kOffice + " --max-sim-time 1 --record-camera mav1 --out " + out.string(),
               nullptr, &err, no_vendor) == 1);
  CHECK(!fs::exists(out));
}

TEST_CASE("ugvmav run --record-camera writes the camera stream at its rate, with a video",
          "[render]") {
  TemporaryDirectory temporary;
  const fs::path out = temporary.path / "run";
  std::string run_err;
  const int run_exit = ugvmav("run " + kOffice +
                                  " --max-sim-time 3 --quiet --video --record-camera mav1:down "
                                  "--set sensors.camera_down.rate=5 --out " +
                                  out.string(),
                              nullptr, &run_err);
  INFO("stderr: " << run_err);
  REQUIRE(run_exit == 0);
  const nlohmann::json summary = jsonOf(out / "summary.json");
  const nlohmann::json recording = summary["camera_recording"];
  CHECK(recording["robot"] == "mav1");
  CHECK(recording["camera"] == "down");
  CHECK(recording["rate_hz"] == 5.0);
  const int frames = recording["frames"];
  CHECK(frames >= 15);
  CHECK(frames <= 16);
  for (int i = 0; i < frames; ++i) {
    char number[16];
    std::snprintf(number, sizeof(number), "%04d", i);
    CHECK(fs::exists(out / "camera" / (std::string("rgb_") + number + ".png")));
    CHECK(fs::exists(out / "camera" / (std::string("depth_") + number + ".png")));
    const nlohmann::json info =
        jsonOf(out / "camera" / (std::string("camera_info_") + number + ".json"));
    CHECK(info["stamp_s"].get<double>() == Approx(0.2 * i).margin(0.006));
  }
  CHECK(fs::file_size(out / "camera.avi") > 1000);
  // The run's own results do not depend on the recording.
  const fs::path plain = temporary.path / "plain";
  REQUIRE(ugvmav("run " + kOffice + " --max-sim-time 3 --quiet --out " + plain.string()) == 0);
  CHECK(readFile(plain / "trajectories.csv") == readFile(out / "trajectories.csv"));

  std::string err;
  CHECK(ugvmav("run " + kOffice + " --max-sim-time 3 --record-camera ugv1:front --out " +
                   (temporary.path / "bad").string(),
               nullptr, &err) == 2);
  CHECK(err.find("--record-camera: ugv1 is a ugv and has no front camera") != std::string::npos);
  CHECK(ugvmav("run " + kOffice + " --max-sim-time 3 --record-camera ghost --out " +
                   (temporary.path / "bad").string(),
               nullptr, &err) == 2);
  CHECK(err.find("--record-camera: 'ghost' is not a robot") != std::string::npos);
  CHECK(ugvmav("run " + kOffice + " --max-sim-time 3 --egl-device 0 --out " +
                   (temporary.path / "bad").string(),
               nullptr, &err) == 2);
  CHECK(err.find("--egl-device: only used with --record-camera") != std::string::npos);
  CHECK(!fs::exists(temporary.path / "bad"));
}

TEST_CASE("ugvmav bench render --json has every camera of every scene and the device", "[render]") {
  std::string out;
  REQUIRE(ugvmav("bench render " + kOffice + " --seconds 0.2 --json", &out) == 0);
  const nlohmann::json figures = nlohmann::json::parse(out);
  CHECK(figures["device"].get<std::string>().find("OpenGL") == std::string::npos);
  CHECK(!figures["device"].get<std::string>().empty());
  for (const char* camera : {"mav1:front", "mav1:down", "ugv1:kinect"}) {
    INFO(camera);
    CHECK(figures["office_1"][camera]["fps"].get<double>() > 1.0);
  }
  CHECK(figures["office_1"]["mav1:front"]["width"] == 640);
  CHECK(figures["office_1"]["mav1:front"]["height"] == 480);
  CHECK(figures["office_1"]["mav1:down"]["width"] == 320);
  CHECK(figures["boxes_200"]["mav1:front"]["fps"].get<double>() > 1.0);
  CHECK(figures["office_1_front_vs_boxes_200"].get<double>() > 0.0);
}

TEST_CASE("ugvmav fuse maps a recorded down camera: Eq. 15 recovers each segment's scale",
          "[render][fusion]") {
  TemporaryDirectory temporary;
  const fs::path run = temporary.path / "run";
  std::string err;
  REQUIRE(ugvmav("run " + kOffice + " --max-sim-time 40 --quiet --record-camera mav1:down --out " +
                     run.string(),
                 nullptr, &err) == 0);
  std::string out;
  const fs::path json = temporary.path / "fusion.json";
  REQUIRE(ugvmav("fuse " + run.string() + " --json " + json.string(), &out, &err) == 0);
  INFO(out << err);
  CHECK(out.find("| segment (frames) |") != std::string::npos);
  const nlohmann::json segments = jsonOf(json);
  REQUIRE(segments.is_array());
  // Segments long enough for Eq. 15 (10 keyframes or more): the scale within 5 % of the visual
  // trajectory's true similarity, the placement within 5 cm and 5 degrees.
  int long_segments = 0;
  for (const auto& segment : segments) {
    if (segment.at("keyframes").get<int>() < 10) continue;
    ++long_segments;
    CHECK(std::abs(segment.at("scale_error").get<double>()) < 0.05);
    CHECK(segment.at("translation_error_m").get<double>() < 0.05);
    CHECK(segment.at("rotation_error_deg").get<double>() < 5.0);
  }
  CHECK(long_segments >= 1);
  // Bad input: one message, exit 2, nothing written.
  const fs::path bad_json = temporary.path / "bad.json";
  CHECK(ugvmav("fuse " + (temporary.path / "missing").string() + " --json " + bad_json.string(),
               nullptr, &err) == 2);
  CHECK(err.find("not a folder") != std::string::npos);
  const fs::path plain = temporary.path / "plain";
  REQUIRE(ugvmav("run " + kOffice + " --max-sim-time 1 --quiet --out " + plain.string()) == 0);
  CHECK(ugvmav("fuse " + plain.string() + " --json " + bad_json.string(), nullptr, &err) == 2);
  CHECK(err.find("--record-camera") != std::string::npos);
  CHECK_FALSE(fs::exists(bad_json));
}

TEST_CASE("a run maps the elevated region from the MAVs' cameras, the same on any threads",
          "[render][fusion]") {
  TemporaryDirectory temporary;
  std::string err;
  const std::string camera = " --max-sim-time 90 --quiet --set planner.aerial_source=camera";
  const fs::path one = temporary.path / "one", two = temporary.path / "two";
  REQUIRE(ugvmav("run " + kOffice + camera + " --threads 1 --out " + one.string(), nullptr, &err) ==
          0);
  REQUIRE(ugvmav("run " + kOffice + camera + " --threads 2 --out " + two.string(), nullptr, &err) ==
          0);
  const nlohmann::json summary = jsonOf(one / "summary.json");
  INFO(summary.dump());
  REQUIRE(summary.contains("camera_mapping"));
  const nlohmann::json& mapping = summary.at("camera_mapping");
  CHECK(mapping.at("frames").get<int>() > 50);
  CHECK(mapping.at("placed_segments").get<int>() >= 1);
  CHECK(mapping.at("points").get<int>() > 100);
  CHECK(summary.at("aerial_points").get<int>() > 0);
  // The frames are rendered and mapped on the stepping thread: the cloud and the robots'
  // trajectories do not depend on the threads.
  CHECK(readFile(one / "aerial.pcd") == readFile(two / "aerial.pcd"));
  CHECK(readFile(one / "trajectories.csv") == readFile(two / "trajectories.csv"));
  // A depth run has no camera_mapping.
  const fs::path depth = temporary.path / "depth";
  REQUIRE(ugvmav("run " + kOffice + " --max-sim-time 5 --quiet --out " + depth.string()) == 0);
  CHECK_FALSE(jsonOf(depth / "summary.json").contains("camera_mapping"));
  // A bad source is refused naming the key.
  CHECK(ugvmav("run " + kOffice + " --set planner.aerial_source=sonar --out " +
                   (temporary.path / "bad").string(),
               nullptr, &err) == 2);
  CHECK(err.find("aerial_source") != std::string::npos);
  CHECK_FALSE(fs::exists(temporary.path / "bad"));
}
