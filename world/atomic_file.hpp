// Writing output files atomically: readers see the old file or the complete new one, never a
// partial file, and a failed write leaves the old file as it was.
#pragma once

#include <filesystem>
#include <functional>
#include <string_view>

namespace ugvmav::world {

/// How far a write is taken before the rename.
enum class Durability {
  Synced,   ///< fsync before the rename: the new file survives a power loss (the default)
  Unsynced  ///< no fsync: atomic for readers and after a crash of the process, not a power loss
            ///< (streams of many small files, such as camera frames)
};

/// Writes `contents` to a temporary file beside `path`, then renames it over `path`.
/// Throws std::runtime_error naming the path when it cannot.
void writeFileAtomically(const std::filesystem::path& path, std::string_view contents,
                         Durability durability = Durability::Synced);

/// For files a library writes itself (a PCD cloud, an LP model, a video): `write` writes the whole
/// file at the temporary path it is given (beside `path`, hidden, with `path`'s extension, so
/// that writers that go by the extension work) and returns true, then the temporary is renamed
/// over `path`. When `write` returns false or throws, the temporary is removed and `path` left as
/// it was; throws std::runtime_error naming `path`.
void writeFileAtomicallyWith(const std::filesystem::path& path,
                             const std::function<bool(const std::filesystem::path&)>& write);

}  // namespace ugvmav::world
