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

TEST_CASE("the marker has a black border and reads differently in each orientation", "[textures]") {
  const std::vector<int>& bits = world::markerBits();
  REQUIRE(bits.size() == 64u);
  for (int i = 0; i < 8; ++i) {
    CHECK(bits[i] == 0);
    CHECK(bits[56 + i] == 0);
    CHECK(bits[i * 8] == 0);
    CHECK(bits[i * 8 + 7] == 0);
  }
  auto rotate = [](const std::vector<int>& grid) {
    std::vector<int> out(64);
    for (int r = 0; r < 8; ++r)
      for (int c = 0; c < 8; ++c) out[c * 8 + (7 - r)] = grid[r * 8 + c];
    return out;
  };
  std::vector<int> turned = bits;
  for (int k = 0; k < 3; ++k) {
    turned = rotate(turned);
    CHECK(turned != bits);
  }
}
