#include "world/image_io.hpp"

#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

namespace ugvmav::world {
namespace {

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
// The most samples an image may have (2^31: 2 GiB of 8-bit samples); bounds the allocation
// for a header that declares more than any map or frame needs.
constexpr std::uint64_t kMaxSamples = std::uint64_t{1} << 31;

bool isPng(const std::vector<unsigned char>& bytes) {
  return bytes.size() >= 8 && std::equal(kPngSignature, kPngSignature + 8, bytes.begin());
}

// ---- Netpbm ----------------------------------------------------------------------------------

// Reads a Netpbm file's header and raster (the formats of netpbm.sourceforge.net/doc: P1-P3
// plain text, P4-P6 raw; comments from '#' to the end of a line between header fields).
class NetpbmReader {
 public:
  explicit NetpbmReader(const std::vector<unsigned char>& bytes) : bytes_(bytes) {}

  /// Whether the bytes start with a Netpbm magic number (P1-P6).
  bool isNetpbm() const {
    return bytes_.size() >= 2 && bytes_[0] == 'P' && bytes_[1] >= '1' && bytes_[1] <= '6';
  }

  /// Reads the magic number, the width and the height; throws ImageError.
  void size(std::uint64_t& width, std::uint64_t& height) {
    if (!isNetpbm()) throw ImageError("not a PNG or Netpbm (PGM/PPM/PBM) image");
    at_ = 2;
    width = number("width");
    height = number("height");
  }

  DecodedImage read() {
    std::uint64_t width = 0, height = 0;
    size(width, height);
    const int kind = bytes_[1] - '0';
    const bool bitmap = kind == 1 || kind == 4;
    const bool raw = kind >= 4;
    DecodedImage image;
    image.channels = (kind == 3 || kind == 6) ? 3 : 1;
    const std::uint64_t max_value = bitmap ? 1 : number("maxval");
    if (width == 0 || height == 0) throw ImageError("Netpbm image with no pixels");
    if (max_value == 0 || max_value > 65535) throw ImageError("Netpbm maxval outside 1-65535");
    const std::uint64_t samples = width * height * static_cast<std::uint64_t>(image.channels);
    if (samples > kMaxSamples) throw ImageError("image too large");
    image.width = static_cast<int>(width);
    image.height = static_cast<int>(height);
    image.max_value = static_cast<std::uint32_t>(max_value);
    // One whitespace character ends the header of a raw image.
    if (at_ >= bytes_.size() || !std::isspace(bytes_[at_])) {
      throw ImageError("Netpbm header not followed by whitespace");
    }
    ++at_;
    // Every sample takes at least one byte (a bitmap's raw row at least one per eight).
    const std::uint64_t least = bitmap && raw ? height * ((width + 7) / 8) : samples;
    if (bytes_.size() - std::min(at_, bytes_.size()) < least) {
      throw ImageError("Netpbm raster truncated");
    }
    image.samples.resize(static_cast<std::size_t>(samples));
    if (bitmap) {
      readBitmap(image, raw);
    } else if (raw) {
      readRaw(image);
    } else {
      readPlain(image);
    }
    return image;
  }

 private:
  void skipSpaceAndComments() {
    while (at_ < bytes_.size() && (std::isspace(bytes_[at_]) || bytes_[at_] == '#')) {
      if (bytes_[at_] == '#') {
        while (at_ < bytes_.size() && bytes_[at_] != '\n' && bytes_[at_] != '\r') ++at_;
      } else {
        ++at_;
      }
    }
  }

  std::uint64_t number(const char* what) {
    skipSpaceAndComments();
    if (at_ >= bytes_.size() || !std::isdigit(bytes_[at_])) {
      throw ImageError(std::string("Netpbm ") + what + " missing or not a number");
    }
    std::uint64_t value = 0;
    for (; at_ < bytes_.size() && std::isdigit(bytes_[at_]); ++at_) {
      value = value * 10 + static_cast<std::uint64_t>(bytes_[at_] - '0');
      if (value > (std::uint64_t{1} << 40))
        throw ImageError(std::string("Netpbm ") + what + " too large");
    }
    return value;
  }

  void readBitmap(DecodedImage& image, bool raw) {
    // 1 is black: stored as 0 of 1, so that a sample is the pixel's lightness.
    if (raw) {
      std::size_t index = 0;
      const std::size_t row_bytes = (static_cast<std::size_t>(image.width) + 7) / 8;
      for (int row = 0; row < image.height; ++row) {
        const unsigned char* bits = bytes_.data() + at_ + row * row_bytes;
        for (int column = 0; column < image.width; ++column) {
          const bool black = (bits[column / 8] >> (7 - column % 8)) & 1;
          image.samples[index++] = black ? 0 : 1;
        }
      }
      return;
    }
    for (std::uint16_t& sample : image.samples) {
      skipSpaceAndComments();
      if (at_ >= bytes_.size()) throw ImageError("Netpbm raster truncated");
      const unsigned char bit = bytes_[at_++];
      if (bit != '0' && bit != '1')
        throw ImageError("Netpbm bitmap holds a character other than 0 or 1");
      sample = bit == '1' ? 0 : 1;
    }
  }

  void readRaw(DecodedImage& image) {
    const bool wide = image.max_value > 255;
    if (wide && (bytes_.size() - at_) / 2 < image.samples.size()) {
      throw ImageError("Netpbm raster truncated");
    }
    const unsigned char* data = bytes_.data() + at_;
    for (std::size_t i = 0; i < image.samples.size(); ++i) {
      const std::uint32_t value =
          wide ? (std::uint32_t{data[2 * i]} << 8) | data[2 * i + 1] : std::uint32_t{data[i]};
      if (value > image.max_value) throw ImageError("Netpbm sample above maxval");
      image.samples[i] = static_cast<std::uint16_t>(value);
    }
  }

  void readPlain(DecodedImage& image) {
    for (std::uint16_t& sample : image.samples) {
      skipSpaceAndComments();
      if (at_ >= bytes_.size()) throw ImageError("Netpbm raster truncated");
      const std::uint64_t value = number("sample");
      if (value > image.max_value) throw ImageError("Netpbm sample above maxval");
      sample = static_cast<std::uint16_t>(value);
    }
  }

  const std::vector<unsigned char>& bytes_;
  std::size_t at_ = 0;
};

// ---- PNG (libpng) ----------------------------------------------------------------------------

struct PngSource {
  const std::vector<unsigned char>* bytes;
  std::size_t at;
};

void readFromMemory(png_structp png, png_bytep data, png_size_t length) {
  auto* source = static_cast<PngSource*>(png_get_io_ptr(png));
  if (source->bytes->size() - source->at < length) png_error(png, "PNG data truncated");
  std::memcpy(data, source->bytes->data() + source->at, length);
  source->at += length;
}

void appendToString(png_structp png, png_bytep data, png_size_t length) {
  static_cast<std::string*>(png_get_io_ptr(png))
      ->append(reinterpret_cast<const char*>(data), length);
}

void flushNothing(png_structp) {}

// libpng reports errors by longjmp to the setjmp of the function that called it: the message is
// kept here, and libpng's own printing to stderr is off.
struct PngErrors {
  char message[160] = "corrupt PNG data";
};

void pngError(png_structp png, png_const_charp message) {
  auto* errors = static_cast<PngErrors*>(png_get_error_ptr(png));
  std::snprintf(errors->message, sizeof errors->message, "%s", message);
  png_longjmp(png, 1);
}

void pngWarning(png_structp, png_const_charp) {}

// Decodes into `image`; false (with the reason in `errors`) on corrupt data. Only plain data
// lives in this frame across setjmp.
bool decodePngInto(const std::vector<unsigned char>& bytes, DecodedImage& image,
                   std::vector<png_bytep>& rows, std::vector<unsigned char>& narrow,
                   PngErrors& errors) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &errors, pngError, pngWarning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  PngSource source{&bytes, 0};
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, &source, readFromMemory);
  png_read_info(png, info);
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, colour_type = 0;
  png_get_IHDR(png, info, &width, &height, &bit_depth, &colour_type, nullptr, nullptr, nullptr);
  png_set_strip_alpha(png);
  if (colour_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if ((colour_type & PNG_COLOR_MASK_COLOR) == 0 && bit_depth < 8) {
    png_set_expand_gray_1_2_4_to_8(png);
  }
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int channels = png_get_channels(png, info);
  const int depth = png_get_bit_depth(png, info);
  if ((channels != 1 && channels != 3) || (depth != 8 && depth != 16) ||
      static_cast<std::uint64_t>(width) * height * channels > kMaxSamples) {
    std::snprintf(errors.message, sizeof errors.message, "unsupported PNG layout or size");
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  image.width = static_cast<int>(width);
  image.height = static_cast<int>(height);
  image.channels = channels;
  image.max_value = depth == 16 ? 65535 : 255;
  const std::size_t row_bytes = png_get_rowbytes(png, info);
  // 16-bit rows are read in PNG's big-endian byte order into the sample buffer's bytes and
  // turned into values below; 8-bit rows into a byte buffer first.
  image.samples.assign(static_cast<std::size_t>(width) * height * channels, 0);
  unsigned char* base = reinterpret_cast<unsigned char*>(image.samples.data());
  if (depth == 8) {
    narrow.resize(row_bytes * height);
    base = narrow.data();
  }
  rows.resize(height);
  for (png_uint_32 row = 0; row < height; ++row) rows[row] = base + row * row_bytes;
  png_read_image(png, rows.data());
  png_destroy_read_struct(&png, &info, nullptr);
  if (depth == 8) {
    std::copy(narrow.begin(), narrow.end(), image.samples.begin());
  } else {
    for (std::uint16_t& sample : image.samples) {
      const auto* pair = reinterpret_cast<const unsigned char*>(&sample);
      sample = static_cast<std::uint16_t>((pair[0] << 8) | pair[1]);
    }
  }
  return true;
}

}  // namespace

bool declaredImageSize(const std::vector<unsigned char>& bytes, std::uint64_t& width,
                       std::uint64_t& height) {
  if (bytes.size() >= 24 && isPng(bytes)) {
    auto big_endian = [&](std::size_t at) {
      return (std::uint64_t{bytes[at]} << 24) | (std::uint64_t{bytes[at + 1]} << 16) |
             (std::uint64_t{bytes[at + 2]} << 8) | std::uint64_t{bytes[at + 3]};
    };
    width = big_endian(16);
    height = big_endian(20);
    return true;
  }
  NetpbmReader reader(bytes);
  if (!reader.isNetpbm()) return false;
  try {
    reader.size(width, height);
  } catch (const ImageError&) {
    return false;
  }
  return true;
}

bool readImageFile(const std::filesystem::path& path, std::vector<unsigned char>& bytes) {
  std::ifstream stream(path, std::ios::binary);
  if (!stream) return false;
  bytes.assign(std::istreambuf_iterator<char>(stream), std::istreambuf_iterator<char>());
  return !stream.bad();
}

DecodedImage decodeImage(const std::vector<unsigned char>& bytes) {
  if (!isPng(bytes)) return NetpbmReader(bytes).read();
  DecodedImage image;
  std::vector<png_bytep> rows;
  std::vector<unsigned char> narrow;
  PngErrors errors;
  if (!decodePngInto(bytes, image, rows, narrow, errors)) throw ImageError(errors.message);
  return image;
}

namespace {

bool encodePngInto(const ImageView& image, PngCompression compression, std::string& out,
                   std::vector<png_bytep>& rows, PngErrors& errors) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &errors, pngError, pngWarning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &out, appendToString, flushNothing);
  // The settings of OpenCV 4.6's PNG encoder (grfmt_png.cpp), so that the files are the same.
  if (compression == PngCompression::Fast) {
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_level(png, Z_BEST_SPEED);
    png_set_compression_strategy(png, Z_RLE);
  } else {
    png_set_compression_level(png, 1);
    png_set_compression_strategy(png, Z_HUFFMAN_ONLY);
  }
  const int colour_type = image.channels == 1   ? PNG_COLOR_TYPE_GRAY
                          : image.channels == 3 ? PNG_COLOR_TYPE_RGB
                                                : PNG_COLOR_TYPE_RGBA;
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), image.bits, colour_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (image.blue_first) png_set_bgr(png);
  if (image.bits == 16) {
    const std::uint16_t probe = 1;
    if (*reinterpret_cast<const unsigned char*>(&probe) == 1) png_set_swap(png);
  }
  rows.resize(static_cast<std::size_t>(image.height));
  for (int row = 0; row < image.height; ++row) {
    rows[row] = const_cast<png_bytep>(static_cast<const unsigned char*>(image.data) +
                                      static_cast<std::size_t>(row) * image.row_bytes);
  }
  png_write_image(png, rows.data());
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

std::string encodePng(const ImageView& image, PngCompression compression) {
  if (image.width <= 0 || image.height <= 0 || image.data == nullptr ||
      (image.channels != 1 && image.channels != 3 && image.channels != 4) ||
      (image.bits != 8 && image.bits != 16) ||
      image.row_bytes < static_cast<std::size_t>(image.width) * image.channels * image.bits / 8) {
    throw ImageError("PNG encoding: unsupported image layout");
  }
  std::string out;
  std::vector<png_bytep> rows;
  PngErrors errors;
  if (!encodePngInto(image, compression, out, rows, errors)) {
    throw ImageError(std::string("PNG encoding failed: ") + errors.message);
  }
  return out;
}

}  // namespace ugvmav::world
