// Writing output files atomically: readers see the old file or the complete new one, never a
// partial file, and a failed write leaves the old file as it was.
#pragma once

#include <filesystem>
#include <string_view>

namespace ugvmav::world {

/// Writes `contents` to a temporary file beside `path`, then renames it over `path`.
/// Throws std::runtime_error naming the path when it cannot.
void writeFileAtomically(const std::filesystem::path& path, std::string_view contents);

}  // namespace ugvmav::world
