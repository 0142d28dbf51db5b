// PNG and Netpbm (PGM/PPM/PBM) images in memory: decoding for the map_server import and the
// run's snapshot video, PNG encoding for camera frames and pictures. libpng and a Netpbm reader,
// so that commands do not load OpenCV's image codecs (and their ~140 shared libraries).
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace ugvmav::world {

/// An image that could not be decoded or encoded; the message says why (no file name: the
/// caller adds it).
class ImageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A decoded image: `channels` samples per pixel (1 grey, 3 red-green-blue; alpha is dropped),
/// rows from the top, each sample in [0, max_value] (255 or 65535 for PNG; the header's maxval
/// for Netpbm, 1 for a bitmap).
struct DecodedImage {
  int width = 0;
  int height = 0;
  int channels = 1;
  std::uint32_t max_value = 255;
  std::vector<std::uint16_t> samples;  ///< width x height x channels, row-major

  /// The sample of `channel` at (column, row), row 0 at the top.
  std::uint16_t at(int column, int row, int channel) const {
    return samples[(static_cast<std::size_t>(row) * width + column) * channels + channel];
  }
};

/// The width and height an image's header declares (PNG's IHDR, a Netpbm header), read
/// without decoding; false for other formats or a header too short to say.
bool declaredImageSize(const std::vector<unsigned char>& bytes, std::uint64_t& width,
                       std::uint64_t& height);

/// Reads a whole image file into `bytes`; false when it cannot be opened or read.
bool readImageFile(const std::filesystem::path& path, std::vector<unsigned char>& bytes);

/// Decodes a PNG (any bit depth and colour type; palette and low bit depths expanded, 16-bit
/// kept) or a Netpbm image (P1-P6). Throws ImageError for other formats and corrupt data.
DecodedImage decodeImage(const std::vector<unsigned char>& bytes);

/// Pixels to encode: `channels` 8-bit or 16-bit samples per pixel (1 grey, 3 colour, 4 colour
/// and alpha), rows of `row_bytes` bytes from the top; `blue_first` when colour pixels are
/// stored blue-green-red (OpenCV's order).
struct ImageView {
  int width = 0;
  int height = 0;
  int channels = 1;
  int bits = 8;  ///< 8 or 16 (16-bit samples in host order)
  const void* data = nullptr;
  std::size_t row_bytes = 0;
  bool blue_first = false;
};

/// How a PNG is compressed. Both give the bytes OpenCV's encoder gives for the same setting:
/// `Fast` as cv::imwrite's default (sub filter, zlib level 1, run-length strategy), `HuffmanOnly`
/// as compression 1 with zlib's Huffman-only strategy (noisy camera frames).
enum class PngCompression { Fast, HuffmanOnly };

/// The PNG file of `image`. Throws ImageError for unsupported layouts.
std::string encodePng(const ImageView& image, PngCompression compression = PngCompression::Fast);

}  // namespace ugvmav::world
