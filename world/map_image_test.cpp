#include "world/map_image.hpp"

#include <catch2/catch.hpp>
#include <fstream>
#include <map>

#include "world/ground_truth.hpp"

namespace world = ugvmav::world;

namespace {

const std::filesystem::path kSource = UGVMAV_SOURCE_DIR;
const std::filesystem::path kMapYaml = kSource / "assets/maps/room_with_corner.yaml";

// Pixel values of a binary PGM (P5, 8 bit), read here without OpenCV, row 0 = top.
std::vector<unsigned char> readPgm(const std::filesystem::path& file, int& width, int& height) {
  std::ifstream stream(file, std::ios::binary);
  std::string magic;
  stream >> magic;
  REQUIRE(magic == "P5");
  auto next_number = [&]() {
    stream >> std::ws;
    while (stream.peek() == '#') {
      std::string comment;
      std::getline(stream, comment);
      stream >> std::ws;
    }
    int value = 0;
    stream >> value;
    return value;
  };
  width = next_number();
  height = next_number();
  REQUIRE(next_number() == 255);
  stream.get();  // the single whitespace after the header
  std::vector<unsigned char> pixels(static_cast<std::size_t>(width) * height);
  stream.read(reinterpret_cast<char*>(pixels.data()), static_cast<std::streamsize>(pixels.size()));
  REQUIRE(stream.gcount() == static_cast<std::streamsize>(pixels.size()));
  return pixels;
}

struct TemporaryDirectory {
  std::filesystem::path path;
  TemporaryDirectory() {
    char name[] = "/tmp/ugvmav_map_test_XXXXXX";
    path = mkdtemp(name);
  }
  ~TemporaryDirectory() { std::filesystem::remove_all(path); }
  void write(const std::string& file, const std::string& text) const {
    std::ofstream(path / file) << text;
  }
};

}  // namespace

TEST_CASE("the map_server import matches the image's free, occupied and unknown cell counts") {
  const world::MapImage map = world::loadMapImage(kMapYaml, "room_with_corner.yaml", 1u << 30);
  int width = 0, height = 0;
  const std::vector<unsigned char> pixels =
      readPgm(kSource / "assets/maps/room_with_corner.pgm", width, height);
  REQUIRE(map.width == width);
  REQUIRE(map.height == height);
  CHECK(map.resolution == 0.1);
  CHECK(map.origin == Eigen::Vector2d(-12.5, -12.5));
  std::map<unsigned char, long> pixel_count;
  for (unsigned char value : pixels) ++pixel_count[value];
  std::map<world::MapCell, long> cell_count;
  for (world::MapCell cell : map.cells) ++cell_count[cell];
  // Explore-Bench blueprints use 254 free, 0 occupied, 205 unknown, and nothing else.
  CHECK(pixel_count.size() == 3);
  CHECK(cell_count[world::MapCell::Free] == pixel_count[254]);
  CHECK(cell_count[world::MapCell::Occupied] == pixel_count[0]);
  CHECK(cell_count[world::MapCell::Unknown] == pixel_count[205]);
  // Image row 0 is the top of the map (largest y).
  for (int column = 0; column < width; ++column) {
    const unsigned char top_left_row_value = pixels[static_cast<std::size_t>(column)];
    const world::MapCell expected = top_left_row_value == 254 ? world::MapCell::Free
                                    : top_left_row_value == 0 ? world::MapCell::Occupied
                                                              : world::MapCell::Unknown;
    CHECK(map.at(column, height - 1) == expected);
  }
}

TEST_CASE("free floor of a map-only scene is the free cells' area") {
  const world::Scene scene = world::parseScene(R"(name: map_only
world: {map_image: assets/maps/room_with_corner.yaml}
robots: [{name: u, type: ugv, pose: [-5, 2, 0]}]
)",
                                               "map_only.yaml", kSource);
  world::GroundTruthParams params;
  params.resolution = 0.1;
  const world::GroundTruth truth(scene, params);
  long free_cells = 0;
  for (world::MapCell cell : scene.map_image->cells) free_cells += cell == world::MapCell::Free;
  CHECK(truth.areaFreeFloor() == Approx(free_cells * 0.01).epsilon(1e-9));
  CHECK(truth.areaElevated() == 0.0);
}

TEST_CASE("a map YAML whose image is missing is rejected") {
  TemporaryDirectory directory;
  directory.write("floor.yaml",
                  "image: missing.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                  "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  try {
    world::loadMapImage(directory.path / "floor.yaml", "maps/floor.yaml", 1u << 30);
    FAIL("accepted");
  } catch (const world::MapImageError& error) {
    CHECK(error.where() == "maps/floor.yaml");
    CHECK_THAT(error.message(), Catch::Contains("map image 'missing.pgm' not found"));
  }
}

TEST_CASE("a corrupt image, a bad key and a missing YAML are rejected with their place") {
  TemporaryDirectory directory;
  directory.write("broken.pgm", "P5\n10 10\n255\nshort");
  directory.write("broken.yaml", "image: broken.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
  CHECK_THROWS_WITH(world::loadMapImage(directory.path / "broken.yaml", "broken.yaml", 1u << 30),
                    Catch::Contains("is not a readable PGM/PNG image"));
  directory.write("key.yaml",
                  "image: broken.pgm\nresolution: 0.05\norigin: [0, 0, 0]\ncolour: 3\n");
  CHECK_THROWS_WITH(world::loadMapImage(directory.path / "key.yaml", "key.yaml", 1u << 30),
                    Catch::Equals("key.yaml:4: unknown key 'colour'"));
  CHECK_THROWS_WITH(world::loadMapImage(directory.path / "none.yaml", "none.yaml", 1u << 30),
                    Catch::Contains("map YAML file not found"));
}

TEST_CASE("negate swaps free and occupied") {
  TemporaryDirectory directory;
  const std::string pixels = {static_cast<char>(0), static_cast<char>(254), static_cast<char>(205),
                              static_cast<char>(254)};
  directory.write("tiny.pgm", "P5\n2 2\n255\n" + pixels);
  directory.write("tiny.yaml", "image: tiny.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 1\n");
  const world::MapImage map = world::loadMapImage(directory.path / "tiny.yaml", "tiny.yaml", 100);
  // Top row (image row 0) is row 1 here: pixel 0 -> free when negated, 254 -> occupied.
  CHECK(map.at(0, 1) == world::MapCell::Free);
  CHECK(map.at(1, 1) == world::MapCell::Occupied);
  CHECK(map.at(1, 0) == world::MapCell::Occupied);
  CHECK_THROWS_WITH(world::loadMapImage(directory.path / "tiny.yaml", "tiny.yaml", 3),
                    Catch::Contains("too many cells"));
}

TEST_CASE("an image whose header declares too many cells is refused before it is decoded") {
  TemporaryDirectory directory;
  // 100000 x 100000 8-bit cells would take 10 GB; the header alone says so.
  directory.write("huge.pgm", "P5\n# a comment\n100000 100000\n255\n" + std::string(16, '\0'));
  directory.write("huge.yaml", "image: huge.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
  CHECK_THROWS_WITH(world::loadMapImage(directory.path / "huge.yaml", "huge.yaml", 1u << 30),
                    Catch::Contains("too many cells"));
  // A PNG's IHDR: 70000 x 70000.
  std::string png = "\x89PNG\r\n\x1a\n";
  png += std::string("\0\0\0\x0dIHDR", 8);
  png += std::string("\0\x01\x11\x70\0\x01\x11\x70", 8);
  png += std::string(16, '\0');
  directory.write("huge.png", png);
  directory.write("png.yaml", "image: huge.png\nresolution: 0.05\norigin: [0, 0, 0]\n");
  CHECK_THROWS_WITH(world::loadMapImage(directory.path / "png.yaml", "png.yaml", 1u << 30),
                    Catch::Contains("too many cells"));
}
