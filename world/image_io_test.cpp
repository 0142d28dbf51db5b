#include "world/image_io.hpp"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

namespace world = ugvmav::world;

namespace {

const std::filesystem::path kSource = UGVMAV_SOURCE_DIR;

std::vector<unsigned char> bytesOf(const std::string& text) {
  return std::vector<unsigned char>(text.begin(), text.end());
}

std::vector<unsigned char> readFile(const std::filesystem::path& file) {
  std::ifstream stream(file, std::ios::binary);
  REQUIRE(stream);
  return std::vector<unsigned char>((std::istreambuf_iterator<char>(stream)),
                                    std::istreambuf_iterator<char>());
}

// A picture with smooth areas, edges and noise, so that every PNG filter and zlib path is used.
cv::Mat testPicture(int type, int width, int height) {
  cv::Mat picture(height, width, type);
  cv::RNG rng(7);
  const int channels = picture.channels();
  for (int row = 0; row < height; ++row) {
    for (int column = 0; column < width; ++column) {
      for (int channel = 0; channel < channels; ++channel) {
        const int smooth = (row * 3 + column * (channel + 1)) % 256;
        const int value = column > width / 2 ? smooth : rng.uniform(0, 256);
        if (picture.depth() == CV_16U) {
          picture.ptr<std::uint16_t>(row)[column * channels + channel] =
              static_cast<std::uint16_t>(value * 257 + rng.uniform(0, 200));
        } else {
          picture.ptr<std::uint8_t>(row)[column * channels + channel] =
              static_cast<std::uint8_t>(value);
        }
      }
    }
  }
  return picture;
}

world::ImageView viewOf(const cv::Mat& picture, bool blue_first) {
  world::ImageView view;
  view.width = picture.cols;
  view.height = picture.rows;
  view.channels = picture.channels();
  view.bits = picture.depth() == CV_16U ? 16 : 8;
  view.data = picture.data;
  view.row_bytes = picture.step[0];
  view.blue_first = blue_first;
  return view;
}

std::string openCvPng(const cv::Mat& picture, const std::vector<int>& parameters) {
  std::vector<unsigned char> png;
  REQUIRE(cv::imencode(".png", picture, png, parameters));
  return std::string(png.begin(), png.end());
}

// decodeImage's samples equal OpenCV's decoding (IMREAD_UNCHANGED) of the same bytes: grey as
// is, colour in OpenCV's blue-green-red order, OpenCV's alpha channel left out.
void requireSameAsOpenCv(const std::vector<unsigned char>& bytes) {
  const world::DecodedImage ours = world::decodeImage(bytes);
  const cv::Mat theirs = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  REQUIRE_FALSE(theirs.empty());
  REQUIRE(ours.width == theirs.cols);
  REQUIRE(ours.height == theirs.rows);
  const int their_channels = theirs.channels();
  REQUIRE(ours.channels == (their_channels >= 3 ? 3 : 1));
  REQUIRE(ours.max_value == (theirs.depth() == CV_16U ? 65535u : 255u));
  std::size_t differences = 0;
  for (int row = 0; row < theirs.rows; ++row) {
    for (int column = 0; column < theirs.cols; ++column) {
      for (int channel = 0; channel < ours.channels; ++channel) {
        const int their_channel = ours.channels == 3 ? 2 - channel : 0;
        const int index = column * their_channels + their_channel;
        const int value = theirs.depth() == CV_16U ? theirs.ptr<std::uint16_t>(row)[index]
                                                   : theirs.ptr<std::uint8_t>(row)[index];
        if (ours.at(column, row, channel) != value) ++differences;
      }
    }
  }
  REQUIRE(differences == 0);
}

}  // namespace

TEST_CASE("encodePng writes the bytes OpenCV's encoder writes for the same setting") {
  SECTION("imwrite's default (Fast) for grey and blue-green-red pictures") {
    for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4}) {
      const cv::Mat picture = testPicture(type, 97, 61);
      CHECK(world::encodePng(viewOf(picture, picture.channels() >= 3)) == openCvPng(picture, {}));
    }
    const cv::Mat wide = testPicture(CV_16UC1, 40, 30);
    CHECK(world::encodePng(viewOf(wide, false)) == openCvPng(wide, {}));
  }
  SECTION("compression 1, Huffman only, as camera frames are written") {
    const std::vector<int> camera = {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY,
                                     cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY};
    const cv::Mat depth = testPicture(CV_16UC1, 80, 60);
    CHECK(world::encodePng(viewOf(depth, false), world::PngCompression::HuffmanOnly) ==
          openCvPng(depth, camera));
    const cv::Mat colour = testPicture(CV_8UC3, 80, 60);
    CHECK(world::encodePng(viewOf(colour, true), world::PngCompression::HuffmanOnly) ==
          openCvPng(colour, camera));
  }
  SECTION("a picture with padded rows encodes as its packed copy") {
    const cv::Mat big = testPicture(CV_8UC3, 50, 20);
    const cv::Mat part = big(cv::Rect(3, 2, 30, 15));
    REQUIRE_FALSE(part.isContinuous());
    CHECK(world::encodePng(viewOf(part, true)) == world::encodePng(viewOf(part.clone(), true)));
  }
  SECTION("unsupported layouts are refused") {
    world::ImageView bad = viewOf(testPicture(CV_8UC1, 4, 4), false);
    bad.channels = 2;
    CHECK_THROWS_AS(world::encodePng(bad), world::ImageError);
    bad.channels = 1;
    bad.bits = 12;
    CHECK_THROWS_AS(world::encodePng(bad), world::ImageError);
  }
}

TEST_CASE("decodeImage reads PNG and PGM as OpenCV does") {
  SECTION("the shipped map_server map") {
    requireSameAsOpenCv(readFile(kSource / "assets/maps/room_with_corner.pgm"));
  }
  SECTION("PNGs of every depth and channel count OpenCV writes, and libpng round trips") {
    for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3}) {
      const cv::Mat picture = testPicture(type, 33, 21);
      const std::string png = openCvPng(picture, {});
      requireSameAsOpenCv(bytesOf(png));
    }
    const cv::Mat depth = testPicture(CV_16UC1, 20, 10);
    const world::DecodedImage back =
        world::decodeImage(bytesOf(world::encodePng(viewOf(depth, false))));
    CHECK(back.at(7, 3, 0) == depth.at<std::uint16_t>(3, 7));
    CHECK(back.at(19, 9, 0) == depth.at<std::uint16_t>(9, 19));
  }
  SECTION("binary PGM, 8 and 16 bit") {
    const cv::Mat grey = testPicture(CV_8UC1, 31, 17);
    std::vector<unsigned char> pgm;
    REQUIRE(cv::imencode(".pgm", grey, pgm));
    requireSameAsOpenCv(pgm);
    const cv::Mat wide = testPicture(CV_16UC1, 31, 17);
    REQUIRE(cv::imencode(".pgm", wide, pgm));
    requireSameAsOpenCv(pgm);
  }
}

TEST_CASE("decodeImage reads every Netpbm kind and scales by the header's maxval") {
  SECTION("plain PGM with comments") {
    const world::DecodedImage image =
        world::decodeImage(bytesOf("P2\n# a comment\n3 2 # width height\n10\n0 5 10\n10 5 0\n"));
    REQUIRE(image.width == 3);
    REQUIRE(image.height == 2);
    CHECK(image.channels == 1);
    CHECK(image.max_value == 10);
    CHECK(image.at(1, 0, 0) == 5);
    CHECK(image.at(0, 1, 0) == 10);
  }
  SECTION("raw PPM, 16 bit, big-endian") {
    const std::string header = "P6 1 1 1000\n";
    std::string bytes = header + std::string("\x03\xe8\x01\xf4\x00\x00", 6);
    const world::DecodedImage image = world::decodeImage(bytesOf(bytes));
    CHECK(image.channels == 3);
    CHECK(image.max_value == 1000);
    CHECK(image.at(0, 0, 0) == 1000);
    CHECK(image.at(0, 0, 1) == 500);
    CHECK(image.at(0, 0, 2) == 0);
  }
  SECTION("bitmaps: 1 is black, stored as 0 of 1") {
    const world::DecodedImage plain = world::decodeImage(bytesOf("P1 3 1\n1 0 1\n"));
    CHECK(plain.max_value == 1);
    CHECK(plain.at(0, 0, 0) == 0);
    CHECK(plain.at(1, 0, 0) == 1);
    const world::DecodedImage raw = world::decodeImage(bytesOf(std::string("P4 9 1\n\x80\x80", 9)));
    CHECK(raw.at(0, 0, 0) == 0);
    CHECK(raw.at(1, 0, 0) == 1);
    CHECK(raw.at(8, 0, 0) == 0);
  }
  SECTION("bad data is refused with a reason") {
    for (const std::string& bad :
         {std::string("P5 4 4 255\n\x01\x02"), std::string("P2 2 1 0\n0 0\n"),
          std::string("P2 2 1 5\n3 9\n"), std::string("P7 1 1 1\n"), std::string("GIF89a"),
          std::string("P5 0 3 255\n"), std::string("P1 2 1\n1 2\n"),
          std::string("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR", 16)}) {
      CHECK_THROWS_AS(world::decodeImage(bytesOf(bad)), world::ImageError);
    }
  }
  SECTION("declared sizes are read from the header alone") {
    std::uint64_t width = 0, height = 0;
    CHECK(world::declaredImageSize(bytesOf("P5\n# c\n4000000 3000000\n255\n"), width, height));
    CHECK(width == 4000000);
    CHECK(height == 3000000);
    CHECK_FALSE(world::declaredImageSize(bytesOf("BM"), width, height));
  }
}
