// Procedural surface textures of the rendered world (carpet, painted walls with posters, wood
// desks with papers on them, cardboard boxes, robot bodies, the MAV's AR marker). Generated in
// code from a fixed integer hash: the same pixels on every machine, no image files to license.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace ugvmav::world {

/// What a rendered surface is made of; each one is a layer of the renderer's texture array.
enum class Material : int {
  Carpet = 0,   ///< the floor
  WallPosters,  ///< painted wall with two posters per 2.5 m
  WallBoard,    ///< painted wall with a notice board
  WallPlain,    ///< painted wall with a skirting board and a light switch
  MapWall,      ///< concrete, walls from a map image
  DeskTop,      ///< wood with papers, a notebook and a mug ring on it
  DeskSide,     ///< darker wood (desk sides, legs)
  Cardboard,    ///< boxes
  Bin,          ///< cylinders (ribbed metal)
  UgvBody,      ///< dark grey with a yellow stripe
  MavBody,      ///< red hull
  Marker,       ///< the AR marker on a MAV's underside (black border, 6 x 6 bits)
  Count
};

/// Side of every texture, pixels.
inline constexpr int kTextureSize = 256;

/// An RGB image, 8 bits per channel, rows top first.
struct Texture {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};

/// The texture of `material`, kTextureSize square. Deterministic.
Texture makeTexture(Material material);

/// The marker's bits, row by row from its top-left corner (1 = white): 6 x 6 inside a one-cell
/// black border on an 8 x 8 grid. Not symmetric under rotation, so its orientation is readable.
const std::vector<int>& markerBits();

/// "carpet", "wall_posters", ... (for messages and docs).
std::string toString(Material material);

}  // namespace ugvmav::world
