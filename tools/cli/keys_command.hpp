// `ugvmav keys`: every key a scene file can set (sensors:, planner:, robots:), with its type,
// range, unit, default and meaning, from the layers' key tables; as text, as the Markdown
// tables of docs/, or written into docs/ between marker comments.
#pragma once

#include <string>
#include <vector>

#include "tools/cli/command.hpp"
#include "world/settings.hpp"

namespace ugvmav::tools {

/// Options of `ugvmav keys`.
struct KeysOptions {
  bool markdown = false;    ///< print the Markdown tables with their marker comments
  std::string update_docs;  ///< write the tables into the *.md files of this directory
};

/// One table of keys: `name` marks it in the docs (<!-- keys:NAME begin --> ... end -->).
struct KeyGroup {
  std::string name;
  std::vector<world::KeyDescription> keys;
};

/// Every settable scene key, by table: sensors (the global switch), sensors.lrf, .sonar,
/// .depth, .marker, .camera_front, .camera_down, .kinect, planner, robots.
std::vector<KeyGroup> keyGroups();

/// One group as a Markdown table between its marker comments (no newline after the end marker).
std::string keyTableMarkdown(const KeyGroup& group);

/// `text` with each marked block of a group in `groups` replaced by the group's table; the
/// names of the groups found are added to `found`.
std::string replaceKeyTables(const std::string& text, const std::vector<KeyGroup>& groups,
                             std::vector<std::string>& found);

/// Prints the keys (or updates the docs); returns the exit code.
int runKeys(const KeysOptions& options);

/// Adds `ugvmav keys` to the command line.
void registerKeys(CLI::App& app, Commands& commands);

}  // namespace ugvmav::tools
