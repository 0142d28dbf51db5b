// Procedural surface textures of the rendered world (carpet, painted walls with posters, wood
// desks with papers on them, cardboard boxes, robot bodies) generated in code from a fixed
// integer hash: the same pixels on every machine, no image files to license; and the MAVs'
// ArUco markers, drawn from OpenCV's predefined dictionary.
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
  DeskTop,      ///< grained wood with papers, a keyboard, notes, a book and a mug ring on it
  DeskSide,     ///< darker wood (desk sides, legs)
  Cardboard,    ///< boxes
  Bin,          ///< cylinders (ribbed metal)
  UgvBody,      ///< dark grey with a yellow stripe
  MavBody,      ///< red hull
  Count         ///< (the desk tops' other variants follow, then the markers: markerLayer)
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

/// Desk tops come in this many variants (layouts of the things on them), chosen by the desk's
/// index in the scene's objects, so that neighbouring desks differ as real ones do.
inline constexpr int kDeskTopVariants = 8;

/// Desk top `variant` (0..kDeskTopVariants - 1; 0 is makeTexture(Material::DeskTop)).
/// Deterministic; throws std::out_of_range for another variant.
Texture deskTopTexture(int variant);

/// The renderer's texture-array layer of desk top `variant` (any integer, taken modulo
/// kDeskTopVariants): variant 0 is Material::DeskTop's layer, the others follow the materials.
inline int deskTopLayer(int variant) {
  const int v = ((variant % kDeskTopVariants) + kDeskTopVariants) % kDeskTopVariants;
  return v == 0 ? static_cast<int>(Material::DeskTop) : static_cast<int>(Material::Count) + v - 1;
}

/// Markers: each MAV carries marker id = its index among the scene's MAVs (0, 1, ...), from
/// ArUco's dictionary DICT_6X6_250 (6 x 6 bits, ids 0..249), which OpenCV's ArUco detector reads.
inline constexpr int kMarkerDictionarySize = 250;
/// Width of the white margin around a marker's black border, in marker cells (a marker is 8 cells
/// wide: the one-cell border and 6 bits); a detector needs a light surround to find the border.
inline constexpr double kMarkerQuietZoneCells = 2.0;

/// The bits of marker `id` of DICT_6X6_250, row by row from its top-left corner (1 = white): 6 x 6
/// inside a one-cell black border on an 8 x 8 grid, as cv::aruco::drawMarker draws it. Throws
/// std::out_of_range for an id outside 0..kMarkerDictionarySize - 1.
std::vector<int> markerBits(int id);

/// The texture of marker `id` (its 8 x 8 cells, kTextureSize square). Deterministic.
Texture markerTexture(int id);

/// The renderer's texture-array layer of marker `id`: after the materials and desk tops.
inline int markerLayer(int id) {
  return static_cast<int>(Material::Count) + kDeskTopVariants - 1 + id;
}

/// "carpet", "wall_posters", ... (for messages and docs).
std::string toString(Material material);

}  // namespace ugvmav::world
