#include "world/map_image.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

#include "world/image_io.hpp"

namespace ugvmav::world {
namespace {

std::string lineWhere(const std::string& file, const YAML::Node& node) {
  const int line = node.Mark().line >= 0 ? node.Mark().line + 1 : 1;
  return file + ":" + std::to_string(line);
}

double mapNumber(const std::string& file, const YAML::Node& key, const YAML::Node& value,
                 const std::string& name) {
  double result = 0.0;
  try {
    if (!value.IsScalar()) throw YAML::Exception(YAML::Mark::null_mark(), "");
    result = value.as<double>();
  } catch (const YAML::Exception&) {
    throw MapImageError(lineWhere(file, key), name + " must be a number");
  }
  if (!std::isfinite(result)) throw MapImageError(lineWhere(file, key), name + " must be finite");
  return result;
}

}  // namespace

MapImage loadMapImage(const std::filesystem::path& yaml_file,
                      const std::string& yaml_path_as_written, std::uint64_t max_cells) {
  const std::string file = yaml_path_as_written;
  std::error_code error;
  if (!std::filesystem::is_regular_file(yaml_file, error)) {
    throw MapImageError(file, "map YAML file not found (" + yaml_file.string() + ")");
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_file.string());
  } catch (const YAML::ParserException& exception) {
    throw MapImageError(file + ":" + std::to_string(exception.mark.line + 1),
                        "YAML syntax error: " + exception.msg);
  } catch (const YAML::Exception& exception) {
    throw MapImageError(file, "cannot be read: " + exception.msg);
  }
  if (!root.IsMap()) throw MapImageError(file + ":1", "a map_server YAML must be a mapping");

  static const std::set<std::string> known = {"image",           "resolution",  "origin", "negate",
                                              "occupied_thresh", "free_thresh", "mode"};
  std::string image_name;
  double resolution = 0.0;
  double origin_x = 0.0, origin_y = 0.0;
  bool negate = false;
  double occupied_threshold = 0.65;
  double free_threshold = 0.196;
  bool have_image = false, have_resolution = false, have_origin = false;
  for (const auto& entry : root) {
    const std::string key = entry.first.Scalar();
    const YAML::Node& value = entry.second;
    if (!known.count(key))
      throw MapImageError(lineWhere(file, entry.first), "unknown key '" + key + "'");
    if (key == "image") {
      if (!value.IsScalar() || value.Scalar().empty()) {
        throw MapImageError(lineWhere(file, entry.first), "image must be a file name");
      }
      image_name = value.Scalar();
      have_image = true;
    } else if (key == "resolution") {
      resolution = mapNumber(file, entry.first, value, "resolution");
      if (resolution <= 0.0)
        throw MapImageError(lineWhere(file, entry.first), "resolution must be positive");
      have_resolution = true;
    } else if (key == "origin") {
      if (!value.IsSequence() || value.size() != 3) {
        throw MapImageError(lineWhere(file, entry.first), "origin must be [x, y, yaw]");
      }
      origin_x = mapNumber(file, entry.first, value[0], "origin x");
      origin_y = mapNumber(file, entry.first, value[1], "origin y");
      const double yaw = mapNumber(file, entry.first, value[2], "origin yaw");
      if (yaw != 0.0) {
        throw MapImageError(lineWhere(file, entry.first),
                            "a rotated map origin (yaw != 0) is not supported");
      }
      have_origin = true;
    } else if (key == "negate") {
      const double number = mapNumber(file, entry.first, value, "negate");
      if (number != 0.0 && number != 1.0)
        throw MapImageError(lineWhere(file, entry.first), "negate must be 0 or 1");
      negate = number == 1.0;
    } else if (key == "occupied_thresh" || key == "free_thresh") {
      const double number = mapNumber(file, entry.first, value, key);
      if (number < 0.0 || number > 1.0)
        throw MapImageError(lineWhere(file, entry.first), key + " must lie in [0, 1]");
      (key == "occupied_thresh" ? occupied_threshold : free_threshold) = number;
    } else if (key == "mode") {
      if (!value.IsScalar() || (value.Scalar() != "trinary" && value.Scalar() != "scale")) {
        throw MapImageError(lineWhere(file, entry.first),
                            "mode must be trinary or scale (raw maps are not supported)");
      }
    }
  }
  if (!have_image) throw MapImageError(file + ":1", "missing required key 'image'");
  if (!have_resolution) throw MapImageError(file + ":1", "missing required key 'resolution'");
  if (!have_origin) throw MapImageError(file + ":1", "missing required key 'origin'");
  if (free_threshold > occupied_threshold) {
    throw MapImageError(file, "free_thresh must not exceed occupied_thresh");
  }

  MapImage map;
  map.yaml_path = yaml_path_as_written;
  map.resolved_yaml_path = yaml_file;
  map.image_path = std::filesystem::path(image_name).is_absolute()
                       ? std::filesystem::path(image_name)
                       : yaml_file.parent_path() / image_name;
  map.resolution = resolution;
  map.origin = Eigen::Vector2d(origin_x, origin_y);

  std::vector<unsigned char> bytes;
  if (!std::filesystem::is_regular_file(map.image_path, error) ||
      !readImageFile(map.image_path, bytes)) {
    throw MapImageError(
        file, "map image '" + image_name + "' not found (" + map.image_path.string() + ")");
  }
  // Images above the limit are refused from their header, before anything is allocated.
  std::uint64_t declared_width = 0, declared_height = 0;
  if (declaredImageSize(bytes, declared_width, declared_height) &&
      declared_width * declared_height > max_cells) {
    throw MapImageError(file, "map image '" + image_name + "' has too many cells");
  }
  DecodedImage image;
  try {
    image = decodeImage(bytes);
  } catch (const ImageError& error) {
    throw MapImageError(file, "map image '" + image_name + "' is not a readable PGM/PNG image (" +
                                  error.what() + ")");
  }
  if (static_cast<std::uint64_t>(image.width) * static_cast<std::uint64_t>(image.height) >
      max_cells) {
    throw MapImageError(file, "map image '" + image_name + "' has too many cells");
  }
  const double full_scale = image.max_value;
  map.width = image.width;
  map.height = image.height;
  map.cells.resize(static_cast<std::size_t>(map.width) * map.height);
  for (int image_row = 0; image_row < image.height; ++image_row) {
    const int row = image.height - 1 - image_row;  // image row 0 is the top (largest y)
    for (int column = 0; column < image.width; ++column) {
      double sum = 0.0;
      for (int channel = 0; channel < image.channels; ++channel) {
        sum += image.at(column, image_row, channel);
      }
      const double value = sum / image.channels / full_scale;
      const double occupancy = negate ? value : 1.0 - value;
      MapCell cell = MapCell::Unknown;
      if (occupancy > occupied_threshold) {
        cell = MapCell::Occupied;
      } else if (occupancy < free_threshold) {
        cell = MapCell::Free;
      }
      map.cells[static_cast<std::size_t>(row) * map.width + column] = cell;
    }
  }
  return map;
}

}  // namespace ugvmav::world
