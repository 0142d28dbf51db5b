#include "tools/cli/topdown.hpp"

#include <fmt/format.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "tools/cli/picture_png.hpp"
#include "tools/cli/scene_summary.hpp"

namespace ugvmav::tools {
namespace {

// Colours, BGR.
const cv::Scalar kOutside(70, 70, 70);
const cv::Scalar kFloor(245, 245, 245);
const cv::Scalar kBelowLaser(90, 140, 190);
const cv::Scalar kElevated(60, 170, 255);
const cv::Scalar kLowObstacle(170, 70, 170);
const cv::Scalar kTallObstacle(25, 25, 25);
const cv::Scalar kUgv(200, 90, 20);
const cv::Scalar kMav(40, 160, 40);
const cv::Scalar kText(20, 20, 20);

cv::Scalar colourOf(world::Surface surface) {
  switch (surface) {
    case world::Surface::Outside:
      return kOutside;
    case world::Surface::Floor:
      return kFloor;
    case world::Surface::BelowLaser:
      return kBelowLaser;
    case world::Surface::Elevated:
      return kElevated;
    case world::Surface::LowObstacle:
      return kLowObstacle;
    case world::Surface::TallObstacle:
      return kTallObstacle;
  }
  return kOutside;
}

}  // namespace

std::string topDownPng(const world::Scene& scene, const world::GroundTruthParams& params) {
  const Eigen::Vector2d margin = Eigen::Vector2d::Constant(scene.wall_thickness);
  const Eigen::Vector2d lower = scene.bounds_min - margin, upper = scene.bounds_max + margin;
  const Eigen::Vector2d pixels = (((upper - lower) / params.resolution).array() + 0.5).floor();
  if (!(pixels.maxCoeff() <= kMaxTopDownPixels) || pixels.minCoeff() < 1.0) {
    throw std::invalid_argument(
        fmt::format("a picture of {:.0f} x {:.0f} pixels is outside 1 to {} pixels a side",
                    pixels.x(), pixels.y(), kMaxTopDownPixels));
  }
  const world::GroundTruth truth(scene, params, lower, upper);
  const int map_height = truth.height();
  const int width = std::max(truth.width(), 240);

  // Legend entries laid out in rows under the map.
  struct Entry {
    cv::Scalar colour;
    std::string label;
  };
  const std::vector<Entry> legend = {{kFloor, "free floor F"},
                                     {kElevated, "elevated A"},
                                     {kLowObstacle, "low, unmappable"},
                                     {kBelowLaser, "below laser"},
                                     {kTallObstacle, "wall / tall"},
                                     {kOutside, "outside"},
                                     {kUgv, "UGV"},
                                     {kMav, "MAV"}};
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const double font_scale = 0.4;
  const int row_height = 16, swatch = 10, padding = 6;
  std::vector<cv::Point> positions;
  int x = padding, rows = 1;
  for (const Entry& entry : legend) {
    int baseline = 0;
    const int entry_width =
        swatch + 4 + cv::getTextSize(entry.label, font, font_scale, 1, &baseline).width + 12;
    if (x + entry_width > width - padding && x > padding) {
      x = padding;
      ++rows;
    }
    positions.emplace_back(x, map_height + padding + (rows - 1) * row_height);
    x += entry_width;
  }
  const int height = map_height + 2 * padding + rows * row_height;

  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int row = 0; row < truth.height(); ++row) {
    for (int column = 0; column < truth.width(); ++column) {
      const cv::Scalar colour = colourOf(truth.surface(column, row));
      image.at<cv::Vec3b>(map_height - 1 - row, column) =
          cv::Vec3b(static_cast<uchar>(colour[0]), static_cast<uchar>(colour[1]),
                    static_cast<uchar>(colour[2]));
    }
  }
  const double pixels_per_metre = 1.0 / params.resolution;
  auto toPixel = [&](const Eigen::Vector2d& point) {
    const Eigen::Vector2d local = (point - truth.origin()) * pixels_per_metre;
    return cv::Point2d(local.x(), map_height - local.y());
  };
  // Partner links first, under the robots.
  for (const world::RobotSpec& robot : scene.robots) {
    if (const world::RobotSpec* partner = scene.findRobot(robot.partner)) {
      cv::line(image, toPixel(robot.position), toPixel(partner->position), kMav, 1, cv::LINE_AA);
    }
  }
  for (const world::RobotSpec& robot : scene.robots) {
    const cv::Scalar colour = robot.type == world::RobotType::Ugv ? kUgv : kMav;
    const double radius = world::defaultFootprintRadius(robot.type);
    const cv::Point2d centre = toPixel(robot.position);
    const int radius_pixels = std::max(2, static_cast<int>(std::lround(radius * pixels_per_metre)));
    cv::circle(image, centre, radius_pixels, colour, cv::FILLED, cv::LINE_AA);
    const Eigen::Vector2d tip =
        robot.position + 1.8 * radius * Eigen::Vector2d(std::cos(robot.yaw), std::sin(robot.yaw));
    cv::line(image, centre, toPixel(tip), colour, 2, cv::LINE_AA);
    // UGV names below-right of the body, MAV names above-right, so a pair's names do not collide.
    const cv::Point2d label_offset = robot.type == world::RobotType::Ugv
                                         ? cv::Point2d(radius_pixels + 2, radius_pixels + 10)
                                         : cv::Point2d(radius_pixels + 2, -radius_pixels - 2);
    cv::putText(image, robot.name, centre + label_offset, font, 0.35, kText, 1, cv::LINE_AA);
  }
  for (std::size_t i = 0; i < legend.size(); ++i) {
    const cv::Point origin = positions[i];
    cv::rectangle(image, cv::Rect(origin.x, origin.y + 2, swatch, swatch), legend[i].colour,
                  cv::FILLED);
    cv::rectangle(image, cv::Rect(origin.x, origin.y + 2, swatch, swatch), kText, 1);
    cv::putText(image, legend[i].label, cv::Point(origin.x + swatch + 4, origin.y + swatch + 1),
                font, font_scale, kText, 1, cv::LINE_AA);
  }
  return encodePicturePng(image);
}

}  // namespace ugvmav::tools
