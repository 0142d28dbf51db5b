#include "world/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace ugvmav::world {

void writeFileAtomically(const std::filesystem::path& path, std::string_view contents,
                         Durability durability) {
  const std::filesystem::path directory = path.has_parent_path() ? path.parent_path() : ".";
  std::string temporary = (directory / ("." + path.filename().string() + ".tmp-XXXXXX")).string();
  const int descriptor = mkstemp(temporary.data());
  if (descriptor < 0) {
    throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(errno));
  }
  const char* data = contents.data();
  std::size_t left = contents.size();
  bool ok = true;
  while (left > 0) {
    const ssize_t written = ::write(descriptor, data, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      ok = false;
      break;
    }
    data += written;
    left -= static_cast<std::size_t>(written);
  }
  const int saved_errno = errno;
  // Files are created readable by others like any output (mkstemp makes them 0600).
  if (ok) ok = ::fchmod(descriptor, 0644) == 0;
  if (ok && durability == Durability::Synced) ok = ::fsync(descriptor) == 0;
  ok = (::close(descriptor) == 0) && ok;
  if (ok) ok = std::rename(temporary.c_str(), path.c_str()) == 0;
  if (!ok) {
    const int error = errno != 0 ? errno : saved_errno;
    ::unlink(temporary.c_str());
    throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(error));
  }
}

void writeFileAtomicallyWith(const std::filesystem::path& path,
                             const std::function<bool(const std::filesystem::path&)>& write) {
  const std::filesystem::path directory = path.has_parent_path() ? path.parent_path() : ".";
  const std::filesystem::path temporary =
      directory / ("." + path.stem().string() + ".partial" + path.extension().string());
  bool written = false;
  try {
    written = write(temporary);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw;
  }
  std::error_code error;
  if (written) std::filesystem::rename(temporary, path, error);
  if (!written || error) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw std::runtime_error("cannot write " + path.string() +
                             (error ? ": " + error.message() : std::string()));
  }
}

}  // namespace ugvmav::world
