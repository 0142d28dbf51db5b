// Import of ROS map_server maps (YAML + PGM/PNG image) as world walls.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

#include "world/scene.hpp"

namespace ugvmav::world {

/// A problem in a map_server YAML or its image: `where` is "FILE" or "FILE:LINE".
class MapImageError : public std::runtime_error {
 public:
  MapImageError(std::string where, const std::string& message)
      : std::runtime_error(where + ": " + message), where_(std::move(where)), message_(message) {}
  const std::string& where() const { return where_; }
  const std::string& message() const { return message_; }

 private:
  std::string where_;
  std::string message_;
};

/// Reads a map_server YAML (image, resolution, origin, negate, occupied_thresh, free_thresh,
/// mode) and its image, classifying each pixel as map_server does in trinary mode:
/// p = (255 - v) / 255 (or v / 255 when negate), occupied if p > occupied_thresh, free if
/// p < free_thresh, unknown otherwise. Colour images use the mean of their colour channels.
/// `max_cells` bounds width x height. Throws MapImageError.
MapImage loadMapImage(const std::filesystem::path& yaml_file,
                      const std::string& yaml_path_as_written, std::uint64_t max_cells);

}  // namespace ugvmav::world
