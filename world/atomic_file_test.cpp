#include "world/atomic_file.hpp"

#include <stdlib.h>

#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;
using namespace ugvmav;

namespace {

std::string contentsOf(const fs::path& file) {
  std::ifstream stream(file, std::ios::binary);
  std::stringstream buffer;
  buffer << stream.rdbuf();
  return buffer.str();
}

struct Directory {
  fs::path path;
  Directory() {
    char name[] = "/tmp/ugvmav_atomic_XXXXXX";
    path = mkdtemp(name);
  }
  ~Directory() { fs::remove_all(path); }
  std::size_t entries() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(path), {}));
  }
};

}  // namespace

TEST_CASE("writeFileAtomically replaces a file whole") {
  const Directory directory;
  const fs::path file = directory.path / "a.txt";
  world::writeFileAtomically(file, "old");
  world::writeFileAtomically(file, "new contents", world::Durability::Unsynced);
  CHECK(contentsOf(file) == "new contents");
  CHECK(directory.entries() == 1);
  CHECK_THROWS_WITH(world::writeFileAtomically(directory.path / "missing" / "b.txt", "x"),
                    Catch::Contains("cannot write"));
}

TEST_CASE("writeFileAtomicallyWith renames what the writer wrote, or leaves the old file") {
  const Directory directory;
  const fs::path file = directory.path / "cloud.pcd";
  world::writeFileAtomically(file, "old");
  fs::path seen;
  world::writeFileAtomicallyWith(file, [&](const fs::path& temporary) {
    seen = temporary;
    std::ofstream(temporary) << "new";
    return true;
  });
  CHECK(seen.extension() == ".pcd");  // writers that go by the extension see the right one
  CHECK(seen.parent_path() == directory.path);
  CHECK(contentsOf(file) == "new");
  CHECK(directory.entries() == 1);
  // A writer that fails: the old file stays, the temporary goes, the error names the file.
  CHECK_THROWS_WITH(world::writeFileAtomicallyWith(file,
                                                   [](const fs::path& temporary) {
                                                     std::ofstream(temporary) << "half";
                                                     return false;
                                                   }),
                    Catch::Contains("cannot write") && Catch::Contains("cloud.pcd"));
  CHECK(contentsOf(file) == "new");
  CHECK(directory.entries() == 1);
  // A writer that throws: the same, and its exception goes on.
  CHECK_THROWS_AS(world::writeFileAtomicallyWith(file,
                                                 [](const fs::path& temporary) -> bool {
                                                   std::ofstream(temporary) << "half";
                                                   throw std::logic_error("writer broke");
                                                 }),
                  std::logic_error);
  CHECK(contentsOf(file) == "new");
  CHECK(directory.entries() == 1);
}
