#include "world/textures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/aruco.hpp>
#include <stdexcept>

namespace ugvmav::world {
namespace {

using Color = std::array<double, 3>;  // 0..255

// A fixed integer hash of (x, y, salt) into [0, 1).
double hash01(int x, int y, int salt) {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 374761393u +
                    static_cast<std::uint32_t>(y) * 668265263u +
                    static_cast<std::uint32_t>(salt) * 2246822519u;
  h = (h ^ (h >> 13)) * 1274126177u;
  h ^= h >> 16;
  return (h & 0xffffff) / static_cast<double>(0x1000000);
}

// Smooth value noise with period `period` pixels (wraps over the texture, so tiles join).
double valueNoise(double x, double y, int period, int salt) {
  const int cells = kTextureSize / period;
  const double fx = x / period, fy = y / period;
  const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
  const double tx = fx - x0, ty = fy - y0;
  auto at = [&](int cx, int cy) {
    return hash01(((cx % cells) + cells) % cells, ((cy % cells) + cells) % cells, salt);
  };
  auto smooth = [](double t) { return t * t * (3.0 - 2.0 * t); };
  const double sx = smooth(tx), sy = smooth(ty);
  const double top = at(x0, y0) * (1 - sx) + at(x0 + 1, y0) * sx;
  const double bottom = at(x0, y0 + 1) * (1 - sx) + at(x0 + 1, y0 + 1) * sx;
  return top * (1 - sy) + bottom * sy;
}

class Canvas {
 public:
  Canvas()
      : texture_{kTextureSize, kTextureSize,
                 std::vector<std::uint8_t>(kTextureSize * kTextureSize * 3)} {}

  void set(int x, int y, const Color& color) {
    if (x < 0 || y < 0 || x >= kTextureSize || y >= kTextureSize) return;
    const std::size_t i = (static_cast<std::size_t>(y) * kTextureSize + x) * 3;
    for (int c = 0; c < 3; ++c)
      texture_.rgb[i + c] = static_cast<std::uint8_t>(std::clamp(std::lround(color[c]), 0L, 255L));
  }
  Color get(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * kTextureSize + x) * 3;
    return {double(texture_.rgb[i]), double(texture_.rgb[i + 1]), double(texture_.rgb[i + 2])};
  }
  // Every pixel from f(x, y).
  template <typename F>
  void fill(F f) {
    for (int y = 0; y < kTextureSize; ++y)
      for (int x = 0; x < kTextureSize; ++x) set(x, y, f(x, y));
  }
  void rect(int x0, int y0, int x1, int y1, const Color& color) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) set(x, y, color);
  }
  // A filled rectangle whose colour is multiplied by f(x, y) in [0, 1].
  template <typename F>
  void shadedRect(int x0, int y0, int x1, int y1, const Color& color, F f) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const double s = f(x, y);
        set(x, y, {color[0] * s, color[1] * s, color[2] * s});
      }
  }
  void disc(double cx, double cy, double r, const Color& color) {
    for (int y = static_cast<int>(cy - r); y <= static_cast<int>(cy + r); ++y)
      for (int x = static_cast<int>(cx - r); x <= static_cast<int>(cx + r); ++x)
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) set(x, y, color);
  }
  void ring(double cx, double cy, double r, double width, const Color& color) {
    for (int y = static_cast<int>(cy - r - width); y <= static_cast<int>(cy + r + width); ++y)
      for (int x = static_cast<int>(cx - r - width); x <= static_cast<int>(cx + r + width); ++x) {
        const double d = std::hypot(x - cx, y - cy);
        if (std::abs(d - r) <= 0.5 * width) set(x, y, color);
      }
  }
  // A page of text: paper with lines of dark words.
  void page(int x0, int y0, int x1, int y1, int salt) {
    rect(x0, y0, x1, y1, {236, 234, 226});
    for (int y = y0 + 6; y + 2 < y1 - 4; y += 6) {
      int x = x0 + 5;
      int word = 0;
      while (x < x1 - 6) {
        const int length = 4 + static_cast<int>(hash01(x, y, salt + word++) * 14);
        const int end = std::min(x + length, x1 - 5);
        rect(x, y, end, y + 2, {60, 60, 70});
        x = end + 3;
      }
    }
  }
  Texture take() { return std::move(texture_); }

 private:
  Texture texture_;
};

Color scale(const Color& color, double s) { return {color[0] * s, color[1] * s, color[2] * s}; }

Color paint(int x, int y) {
  const double n = 0.94 + 0.06 * valueNoise(x, y, 8, 11);
  return scale({228, 224, 212}, n);
}

// The lower part of every wall: a skirting board (the texture's bottom rows; v up = wall up).
void skirting(Canvas& canvas) {
  canvas.rect(0, kTextureSize - 10, kTextureSize, kTextureSize, {120, 96, 70});
  canvas.rect(0, kTextureSize - 11, kTextureSize, kTextureSize - 10, {90, 70, 50});
}

void poster(Canvas& canvas, int x0, int y0, int x1, int y1, int salt) {
  canvas.rect(x0 - 2, y0 - 2, x1 + 2, y1 + 2, {40, 40, 40});
  const Color palette[5] = {
      {200, 60, 50}, {40, 110, 180}, {240, 190, 40}, {60, 150, 80}, {150, 70, 160}};
  const Color background = palette[salt % 5];
  canvas.rect(x0, y0, x1, y1, background);
  // Shapes: circles and bars in the other colours, then a title bar.
  for (int k = 0; k < 6; ++k) {
    const double cx = x0 + hash01(k, 1, salt) * (x1 - x0);
    const double cy = y0 + hash01(k, 2, salt) * (y1 - y0) * 0.7;
    const double r = 4 + hash01(k, 3, salt) * 0.18 * (x1 - x0);
    const Color color = palette[(salt + k + 1) % 5];
    if (k % 2 == 0) {
      canvas.disc(cx, cy, r, color);
    } else {
      canvas.rect(static_cast<int>(cx - r), static_cast<int>(cy - r / 3),
                  std::min(x1, static_cast<int>(cx + r)), static_cast<int>(cy + r / 3), color);
    }
  }
  canvas.rect(x0 + 4, y1 - 14, x1 - 4, y1 - 4, {250, 250, 250});
  for (int x = x0 + 7; x < x1 - 8; x += 5)
    if (hash01(x, 7, salt) > 0.3) canvas.rect(x, y1 - 11, x + 3, y1 - 7, {30, 30, 30});
}

Texture carpet() {
  Canvas canvas;
  // Carpet tiles of 64 px (0.25 m), each with its own shade and pile direction, grey-blue.
  canvas.fill([](int x, int y) {
    const int tile_x = x / 64, tile_y = y / 64;
    const double shade = 0.85 + 0.15 * hash01(tile_x, tile_y, 3);
    const bool along = ((tile_x + tile_y) % 2) == 0;
    const double pile = 0.9 + 0.1 * std::sin((along ? x : y) * 1.3);
    const double fleck = hash01(x, y, 5) > 0.97 ? 0.7 : 1.0;
    const double n = 0.85 + 0.3 * valueNoise(x, y, 4, 7);
    const double edge = (x % 64 == 0 || y % 64 == 0) ? 0.75 : 1.0;
    return scale({96, 108, 128}, shade * pile * fleck * n * edge);
  });
  return canvas.take();
}

Texture wallPosters() {
  Canvas canvas;
  canvas.fill(paint);
  skirting(canvas);
  // v runs over the wall height (0 at the top row = 2.5 m), u over 2.5 m of wall.
  poster(canvas, 20, 70, 100, 170, 1);
  poster(canvas, 150, 60, 230, 140, 3);
  canvas.rect(200, 150, 206, 160, {245, 245, 240});  // light switch
  return canvas.take();
}

Texture wallBoard() {
  Canvas canvas;
  canvas.fill(paint);
  skirting(canvas);
  // A cork notice board with notes and pages pinned on it, and a clock.
  canvas.rect(30, 60, 200, 160, {110, 80, 50});
  canvas.shadedRect(34, 64, 196, 156, {190, 150, 100},
                    [](int x, int y) { return 0.85 + 0.15 * hash01(x / 2, y / 2, 21); });
  for (int k = 0; k < 9; ++k) {
    const int x = 40 + static_cast<int>(hash01(k, 0, 23) * 120);
    const int y = 70 + static_cast<int>(hash01(k, 1, 23) * 60);
    if (k % 3 == 0) {
      canvas.page(x, y, x + 30, y + 40, 40 + k);
    } else {
      const Color notes[3] = {{250, 240, 110}, {250, 170, 190}, {150, 220, 250}};
      canvas.rect(x, y, x + 22, y + 22, notes[k % 3]);
      canvas.rect(x + 3, y + 6, x + 18, y + 8, {70, 70, 70});
      canvas.rect(x + 3, y + 12, x + 14, y + 14, {70, 70, 70});
    }
    canvas.disc(x + 10, y + 2, 2, {200, 30, 30});
  }
  canvas.disc(228, 50, 16, {40, 40, 40});
  canvas.disc(228, 50, 14, {250, 250, 250});
  canvas.rect(227, 38, 229, 51, {20, 20, 20});
  canvas.rect(228, 49, 238, 51, {20, 20, 20});
  return canvas.take();
}

Texture wallPlain() {
  Canvas canvas;
  canvas.fill(paint);
  skirting(canvas);
  // A door-height frame of a whiteboard and a socket.
  canvas.rect(60, 80, 196, 150, {170, 170, 175});
  canvas.rect(63, 83, 193, 147, {245, 246, 248});
  for (int k = 0; k < 5; ++k) {
    const int y = 92 + 10 * k;
    const int length = 30 + static_cast<int>(hash01(k, 4, 31) * 90);
    canvas.rect(72, y, 72 + length, y + 2, k % 2 ? Color{30, 60, 160} : Color{40, 40, 40});
  }
  canvas.rect(120, 220, 132, 230, {240, 240, 235});
  canvas.rect(123, 223, 125, 227, {60, 60, 60});
  canvas.rect(127, 223, 129, 227, {60, 60, 60});
  return canvas.take();
}

Texture mapWall() {
  Canvas canvas;
  canvas.fill([](int x, int y) {
    const double n = 0.75 + 0.25 * valueNoise(x, y, 16, 41) + 0.08 * (hash01(x, y, 43) - 0.5);
    const double joint = (y % 64 < 2 || (x + (y / 64) * 32) % 128 < 2) ? 0.7 : 1.0;
    return scale({170, 168, 162}, n * joint);
  });
  return canvas.take();
}

double grain(int x, int y, int salt) {
  const double warp = 6.0 * valueNoise(x, y, 32, salt);
  return 0.8 + 0.2 * std::sin((y + warp) * 0.45 + 2.0 * valueNoise(x, y, 64, salt + 1));
}

// Wood seen closely: the coarse grain, fine streaks along it and dark pores, so that a camera a
// metre above a desk finds corners on the wood itself.
double closeGrain(int x, int y, int salt) {
  const double streaks = 0.86 + 0.14 * valueNoise(x / 6.0, y, 2, salt + 2);
  const double pores = hash01(x, y, salt + 3) > 0.96 ? 0.62 : 1.0;
  const double knot = hash01(x / 3, y / 2, salt + 4) > 0.985 ? 0.75 : 1.0;
  return grain(x, y, salt) * streaks * pores * knot;
}

// A sticky note with two lines of handwriting.
void stickyNote(Canvas& canvas, int x0, int y0, int salt) {
  const Color notes[3] = {{250, 238, 100}, {250, 168, 188}, {140, 214, 250}};
  canvas.rect(x0, y0, x0 + 18, y0 + 18, notes[salt % 3]);
  for (int line = 0; line < 3; ++line) {
    const int y = y0 + 4 + 5 * line;
    const int length = 6 + static_cast<int>(hash01(line, salt, 7) * 9);
    for (int x = x0 + 2; x < x0 + 2 + length; ++x)
      canvas.set(x, y + static_cast<int>(hash01(x, line, salt) * 2.0), {40, 40, 90});
  }
}

// A printed photograph or magazine: blocks of colour in a frame.
void photo(Canvas& canvas, int x0, int y0, int x1, int y1, int salt) {
  canvas.rect(x0 - 2, y0 - 2, x1 + 2, y1 + 2, {245, 245, 245});
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const double r = hash01(x / 5, y / 4, salt), g = hash01(x / 7, y / 3, salt + 1),
                   b = hash01(x / 4, y / 6, salt + 2);
      canvas.set(x, y, {40 + 200 * r, 40 + 180 * g, 40 + 200 * b});
    }
}

// A working desk seen from above over its whole top (u along its length), one of
// kDeskTopVariants: the grained wood with papers (some overlapping), a notebook, a photograph
// or tablet, a book, sticky notes, pens and a mug ring, laid out by the variant's own hash. No
// two variants look alike and no item repeats a pattern (a keyboard's grid of keys, tried, makes
// a monocular tracker match the wrong key), so that neighbouring desks are not mistaken for each
// other.
Texture deskTop(int variant) {
  const int salt = 500 + 37 * variant;
  Canvas canvas;
  canvas.fill([salt](int x, int y) { return scale({176, 128, 84}, closeGrain(x, y, salt)); });
  auto at = [salt](int k, int axis, int low, int high) {
    return low + static_cast<int>(hash01(k, axis, salt) * (high - low));
  };
  for (int k = 0; k < 4; ++k) {  // pages, 60 x 90 texels (0.37 x 0.28 m on a 1.6 x 0.8 m top)
    const int x = at(k, 0, 0, 196), y = at(k, 1, 0, 166);
    canvas.page(x, y, x + 60, y + 90, salt + 10 + k);
  }
  {  // a notebook with a printed cover
    const int x = at(10, 0, 0, 170), y = at(10, 1, 0, 180);
    const Color covers[4] = {{30, 60, 120}, {30, 110, 60}, {120, 40, 40}, {60, 60, 60}};
    canvas.rect(x, y, x + 86, y + 76, covers[variant % 4]);
    for (int k = 0; k < 7; ++k) {
      const int cx = x + 8 + at(20 + k, 0, 0, 62), cy = y + 8 + at(20 + k, 1, 0, 54);
      canvas.rect(cx, cy, cx + 4 + at(30 + k, 0, 0, 12), cy + 3 + at(30 + k, 1, 0, 8),
                  {230, 200, 60});
    }
    canvas.rect(x + 40, y, x + 44, y + 76, {20, 30, 60});
  }
  {  // a photograph, a magazine or a tablet's screen
    const int x = at(11, 0, 4, 200), y = at(11, 1, 4, 210);
    canvas.rect(x - 4, y - 4, x + 48, y + 36, {30, 30, 34});
    photo(canvas, x, y, x + 44, y + 32, salt + 20);
  }
  {  // a book with a printed title
    const int x = at(12, 0, 0, 206), y = at(12, 1, 0, 220);
    const Color spines[3] = {{150, 40, 40}, {40, 90, 150}, {200, 160, 40}};
    canvas.rect(x, y, x + 46, y + 30, spines[variant % 3]);
    for (int tx = x + 6; tx < x + 40; tx += 4)
      if (hash01(tx, 3, salt) > 0.35) canvas.rect(tx, y + 10, tx + 3, y + 16, {240, 220, 180});
  }
  for (int k = 0; k < 6; ++k)
    stickyNote(canvas, at(40 + k, 0, 4, 234), at(40 + k, 1, 4, 234), salt + k);
  for (int k = 0; k < 2; ++k) {  // pens
    const int x = at(50 + k, 0, 4, 200), y = at(50 + k, 1, 4, 246);
    canvas.rect(x, y, x + 50, y + 5, {20, 20, 20});
    canvas.rect(x, y, x + 10, y + 5, k == 0 ? Color{200, 30, 30} : Color{30, 30, 200});
  }
  canvas.ring(at(60, 0, 20, 236), at(60, 1, 20, 236), 14, 3, {120, 80, 50});
  return canvas.take();
}

Texture deskSide() {
  Canvas canvas;
  canvas.fill([](int x, int y) { return scale({120, 84, 54}, grain(y, x, 71)); });
  return canvas.take();
}

Texture cardboard() {
  Canvas canvas;
  canvas.fill([](int x, int y) {
    const double n = 0.9 + 0.1 * valueNoise(x, y, 8, 81) + 0.05 * std::sin(x * 0.8);
    return scale({196, 160, 110}, n);
  });
  // Packing tape and a printed label with a bar code.
  canvas.rect(118, 0, 138, kTextureSize, {215, 190, 140});
  canvas.rect(30, 40, 100, 90, {245, 245, 245});
  for (int x = 36; x < 94; x += 3)
    if (hash01(x, 0, 83) > 0.4) canvas.rect(x, 48, x + 2, 70, {10, 10, 10});
  canvas.rect(36, 76, 90, 80, {60, 60, 60});
  canvas.rect(170, 170, 230, 178, {30, 30, 30});
  canvas.rect(196, 150, 204, 178, {30, 30, 30});  // "this way up"
  return canvas.take();
}

Texture bin() {
  Canvas canvas;
  canvas.fill([](int x, int y) {
    const double rib = 0.8 + 0.2 * std::cos(x * 0.4);
    const double n = 0.95 + 0.05 * hash01(x, y, 91);
    return scale({110, 140, 120}, rib * n * (y < 16 ? 0.6 : 1.0));
  });
  return canvas.take();
}

Texture ugvBody() {
  Canvas canvas;
  canvas.fill([](int x, int y) { return scale({60, 62, 66}, 0.9 + 0.1 * hash01(x, y, 101)); });
  canvas.rect(0, 100, kTextureSize, 130, {230, 190, 30});
  for (int x = 0; x < kTextureSize; x += 32) canvas.rect(x, 100, x + 12, 130, {30, 30, 30});
  return canvas.take();
}

Texture mavBody() {
  Canvas canvas;
  canvas.fill([](int x, int y) { return scale({200, 50, 40}, 0.9 + 0.1 * hash01(x, y, 111)); });
  canvas.rect(0, 0, kTextureSize, 20, {40, 40, 40});
  return canvas.take();
}

}  // namespace

std::vector<int> markerBits(int id) {
  if (id < 0 || id >= kMarkerDictionarySize)
    throw std::out_of_range(
        fmt::format("marker id {}: DICT_6X6_250 has ids 0 to {}", id, kMarkerDictionarySize - 1));
  static const cv::Ptr<cv::aruco::Dictionary> dictionary =
      cv::aruco::getPredefinedDictionary(cv::aruco::DICT_6X6_250);
  // One pixel per cell: 6 x 6 bits inside a one-cell border (255 = white).
  cv::Mat image;
  dictionary->drawMarker(id, 8, image, 1);
  std::vector<int> grid(64, 0);
  for (int row = 0; row < 8; ++row)
    for (int column = 0; column < 8; ++column)
      grid[static_cast<std::size_t>(row * 8 + column)] = image.at<std::uint8_t>(row, column) > 127;
  return grid;
}

Texture markerTexture(int id) {
  Canvas canvas;
  const std::vector<int> bits = markerBits(id);
  const int cell = kTextureSize / 8;
  canvas.fill([&](int x, int y) {
    const int column = x / cell, row = y / cell;
    const bool white = bits[static_cast<std::size_t>(row * 8 + column)] != 0;
    return white ? Color{245, 245, 245} : Color{15, 15, 15};
  });
  return canvas.take();
}

Texture deskTopTexture(int variant) {
  if (variant < 0 || variant >= kDeskTopVariants)
    throw std::out_of_range(
        fmt::format("deskTopTexture: variant {} (0..{})", variant, kDeskTopVariants - 1));
  return deskTop(variant);
}

Texture makeTexture(Material material) {
  switch (material) {
    case Material::Carpet:
      return carpet();
    case Material::WallPosters:
      return wallPosters();
    case Material::WallBoard:
      return wallBoard();
    case Material::WallPlain:
      return wallPlain();
    case Material::MapWall:
      return mapWall();
    case Material::DeskTop:
      return deskTop(0);
    case Material::DeskSide:
      return deskSide();
    case Material::Cardboard:
      return cardboard();
    case Material::Bin:
      return bin();
    case Material::UgvBody:
      return ugvBody();
    case Material::MavBody:
      return mavBody();
    case Material::Count:
      break;
  }
  throw std::invalid_argument("makeTexture: not a material");
}

std::string toString(Material material) {
  switch (material) {
    case Material::Carpet:
      return "carpet";
    case Material::WallPosters:
      return "wall_posters";
    case Material::WallBoard:
      return "wall_board";
    case Material::WallPlain:
      return "wall_plain";
    case Material::MapWall:
      return "map_wall";
    case Material::DeskTop:
      return "desk_top";
    case Material::DeskSide:
      return "desk_side";
    case Material::Cardboard:
      return "cardboard";
    case Material::Bin:
      return "bin";
    case Material::UgvBody:
      return "ugv_body";
    case Material::MavBody:
      return "mav_body";
    case Material::Count:
      break;
  }
  return "unknown";
}

}  // namespace ugvmav::world
