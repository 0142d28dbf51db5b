#include "world/textures.hpp"

#include <catch2/catch.hpp>
#include <set>

namespace world = ugvmav::world;

TEST_CASE("every material has its own deterministic texture", "[textures]") {
  std::set<std::vector<std::uint8_t>> seen;
  for (int m = 0; m < static_cast<int>(world::Material::Count); ++m) {
    const auto material = static_cast<world::Material>(m);
    const world::Texture texture = world::makeTexture(material);
    INFO(world::toString(material));
    CHECK(texture.width == world::kTextureSize);
    CHECK(texture.height == world::kTextureSize);
    REQUIRE(texture.rgb.size() == 3u * world::kTextureSize * world::kTextureSize);
    CHECK(world::makeTexture(material).rgb == texture.rgb);
    // Visual features: many distinct colours, not a flat fill.
    std::set<int> colours;
    for (std::size_t i = 0; i < texture.rgb.size(); i += 3)
      colours.insert(texture.rgb[i] << 16 | texture.rgb[i + 1] << 8 | texture.rgb[i + 2]);
    CHECK(colours.size() >= 2u);
    seen.insert(texture.rgb);
    CHECK(world::toString(material) != "unknown");
  }
  CHECK(seen.size() == static_cast<std::size_t>(world::Material::Count));
}

TEST_CASE("each MAV's marker is an ArUco DICT_6X6_250 marker, readable in one orientation only",
          "[textures]") {
  auto rotate = [](const std::vector<int>& grid) {
    std::vector<int> out(64);
    for (int r = 0; r < 8; ++r)
      for (int c = 0; c < 8; ++c) out[c * 8 + (7 - r)] = grid[r * 8 + c];
    return out;
  };
  std::set<std::vector<int>> seen;
  for (const int id : {0, 1, 2, 5, 11, 249}) {
    const std::vector<int> bits = world::markerBits(id);
    INFO("marker " << id);
    REQUIRE(bits.size() == 64u);
    int white = 0;
    for (int i = 0; i < 8; ++i) {
      CHECK(bits[i] == 0);
      CHECK(bits[56 + i] == 0);
      CHECK(bits[i * 8] == 0);
      CHECK(bits[i * 8 + 7] == 0);
    }
    for (const int bit : bits) white += bit;
    CHECK(white > 4);
    CHECK(white < 32);
    std::vector<int> turned = bits;
    for (int k = 0; k < 3; ++k) {
      turned = rotate(turned);
      CHECK(turned != bits);
    }
    CHECK(seen.insert(bits).second);
    // Its texture: the same cells, 32 pixels each.
    const world::Texture texture = world::markerTexture(id);
    REQUIRE(texture.rgb.size() == 3u * world::kTextureSize * world::kTextureSize);
    const int cell = world::kTextureSize / 8;
    for (int row = 0; row < 8; ++row)
      for (int column = 0; column < 8; ++column) {
        const std::size_t pixel = static_cast<std::size_t>(
            (row * cell + cell / 2) * world::kTextureSize + column * cell + cell / 2);
        CHECK((texture.rgb[3 * pixel] > 127) == (bits[row * 8 + column] != 0));
      }
  }
  CHECK(world::markerLayer(0) ==
        static_cast<int>(world::Material::Count) + world::kDeskTopVariants - 1);
  CHECK_THROWS_AS(world::markerBits(-1), std::out_of_range);
  CHECK_THROWS_AS(world::markerBits(world::kMarkerDictionarySize), std::out_of_range);
}

TEST_CASE("desk tops come in distinct deterministic variants, each in its own layer",
          "[textures]") {
  std::set<std::vector<std::uint8_t>> seen;
  std::set<int> layers;
  for (int v = 0; v < world::kDeskTopVariants; ++v) {
    INFO("variant " << v);
    const world::Texture texture = world::deskTopTexture(v);
    REQUIRE(texture.rgb.size() == 3u * world::kTextureSize * world::kTextureSize);
    CHECK(world::deskTopTexture(v).rgb == texture.rgb);
    CHECK(seen.insert(texture.rgb).second);
    const int layer = world::deskTopLayer(v);
    CHECK(layers.insert(layer).second);
    CHECK(layer < world::markerLayer(0));
    CHECK((layer == static_cast<int>(world::Material::DeskTop) ||
           layer >= static_cast<int>(world::Material::Count)));
    CHECK(world::deskTopLayer(v + world::kDeskTopVariants) == layer);
  }
  CHECK(world::deskTopTexture(0).rgb == world::makeTexture(world::Material::DeskTop).rgb);
  CHECK(world::deskTopLayer(-1) == world::deskTopLayer(world::kDeskTopVariants - 1));
  CHECK_THROWS_AS(world::deskTopTexture(world::kDeskTopVariants), std::out_of_range);
  CHECK_THROWS_AS(world::deskTopTexture(-1), std::out_of_range);
}
