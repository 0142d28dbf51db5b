// The PNG file of a picture drawn with OpenCV (top-down views, map pictures): included only by the
// .cpp files that draw with OpenCV.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "world/image_io.hpp"

namespace ugvmav::tools {

/// The PNG of an 8-bit grey or blue-green-red picture, compressed as cv::imwrite does by default.
inline std::string encodePicturePng(const cv::Mat& picture) {
  world::ImageView view;
  view.width = picture.cols;
  view.height = picture.rows;
  view.channels = picture.channels();
  view.bits = picture.depth() == CV_16U ? 16 : 8;
  view.data = picture.data;
  view.row_bytes = picture.step[0];
  view.blue_first = picture.channels() >= 3;
  return world::encodePng(view, world::PngCompression::Fast);
}

}  // namespace ugvmav::tools
