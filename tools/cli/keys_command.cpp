#include "tools/cli/keys_command.hpp"

#include <CLI/CLI.hpp>
#include <memory>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "planner/planner_config.hpp"
#include "robots/robot_config.hpp"
#include "sensors/sensor_config.hpp"
#include "tools/cli/cli_common.hpp"
#include "world/atomic_file.hpp"

namespace ugvmav::tools {
namespace {

std::string beginMarker(const std::string& name) { return "<!-- keys:" + name + " begin -->"; }
std::string endMarker(const std::string& name) { return "<!-- keys:" + name + " end -->"; }

// A table cell: `|` escaped.
std::string cell(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string code(const std::string& text) { return text.empty() ? "" : "`" + cell(text) + "`"; }

std::string readFile(const std::filesystem::path& file) {
  std::ifstream stream(file, std::ios::binary);
  std::stringstream buffer;
  buffer << stream.rdbuf();
  return buffer.str();
}

}  // namespace

std::vector<KeyGroup> keyGroups() {
  std::vector<KeyGroup> groups;
  const std::vector<world::KeyDescription> sensors =
      world::describeKeys(sensors::sensorConfigKeys(), "sensors");
  KeyGroup top{"sensors", {}};
  for (const world::KeyDescription& key : sensors)
    if (std::count(key.path.begin(), key.path.end(), '.') == 1) top.keys.push_back(key);
  groups.push_back(top);
  for (const char* section :
       {"lrf", "sonar", "depth", "marker", "camera_front", "camera_down", "kinect"}) {
    KeyGroup group{std::string("sensors.") + section, {}};
    for (const world::KeyDescription& key : sensors)
      if (key.path.rfind(group.name + ".", 0) == 0) group.keys.push_back(key);
    groups.push_back(group);
  }
  groups.push_back({"planner", world::describeKeys(planner::plannerKeys(), "planner")});
  groups.push_back({"robots", world::describeKeys(robots::fleetKeys(), "robots")});
  return groups;
}

std::string keyTableMarkdown(const KeyGroup& group) {
  std::string out = beginMarker(group.name) + "\n";
  out += "| key | type | range | unit | default | meaning |\n";
  out += "|---|---|---|---|---|---|\n";
  for (const world::KeyDescription& key : group.keys) {
    out += "| " + code(key.path) + " | " + cell(key.type) + " | " + cell(key.range) + " | " +
           cell(key.unit) + " | " + code(key.default_value) + " | " + cell(key.doc) + " |\n";
  }
  out += endMarker(group.name);
  return out;
}

std::string replaceKeyTables(const std::string& text, const std::vector<KeyGroup>& groups,
                             std::vector<std::string>& found) {
  std::string result = text;
  for (const KeyGroup& group : groups) {
    const std::string begin = beginMarker(group.name), end = endMarker(group.name);
    std::size_t from = 0;
    while (true) {
      const std::size_t start = result.find(begin, from);
      if (start == std::string::npos) break;
      const std::size_t stop = result.find(end, start);
      if (stop == std::string::npos) break;
      const std::string table = keyTableMarkdown(group);
      result.replace(start, stop + end.size() - start, table);
      from = start + table.size();
      if (std::find(found.begin(), found.end(), group.name) == found.end())
        found.push_back(group.name);
    }
  }
  return result;
}

int runKeys(const KeysOptions& options) {
  const std::vector<KeyGroup> groups = keyGroups();
  if (!options.update_docs.empty()) {
    const std::filesystem::path directory(options.update_docs);
    std::error_code error;
    if (!std::filesystem::is_directory(directory, error))
      throw InputError("--update-docs: " + options.update_docs + " is not a directory");
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(directory))
      if (entry.is_regular_file() && entry.path().extension() == ".md")
        files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    std::vector<std::string> found;
    for (const std::filesystem::path& file : files) {
      const std::string text = readFile(file);
      const std::string updated = replaceKeyTables(text, groups, found);
      if (updated == text) continue;
      world::writeFileAtomically(file, updated);
      std::cout << "updated " << file.string() << "\n";
    }
    for (const KeyGroup& group : groups) {
      if (std::find(found.begin(), found.end(), group.name) == found.end())
        std::cerr << "ugvmav keys: no table '" << group.name << "' in " << options.update_docs
                  << " (mark one with " << beginMarker(group.name) << " ... "
                  << endMarker(group.name) << ")\n";
    }
    return kExitOk;
  }
  if (options.markdown) {
    for (const KeyGroup& group : groups) std::cout << keyTableMarkdown(group) << "\n\n";
    return kExitOk;
  }
  std::vector<std::vector<std::string>> rows = {
      {"key", "type", "range", "unit", "default", "meaning"}};
  for (const KeyGroup& group : groups)
    for (const world::KeyDescription& key : group.keys)
      rows.push_back({key.path, key.type, key.range, key.unit, key.default_value, key.doc});
  std::vector<std::size_t> widths(5, 0);
  for (const auto& row : rows)
    for (std::size_t i = 0; i < widths.size(); ++i) widths[i] = std::max(widths[i], row[i].size());
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t i = 0; i < widths.size(); ++i)
      line += row[i] + std::string(widths[i] - row[i].size() + 2, ' ');
    std::cout << line << row[5] << "\n";
  }
  std::cout << "\nPer robot: sensors.robots.NAME.SECTION.KEY overrides a sensor key for one robot "
               "(a UGV: lrf, marker, kinect; a MAV: sonar, depth, camera_front, camera_down).\n";
  return kExitOk;
}

void registerKeys(CLI::App& app, Commands& commands) {
  auto options = std::make_shared<KeysOptions>();
  CLI::App* keys = app.add_subcommand(
      "keys", "Print every settable scene key: type, range, unit, default, meaning");
  keys->add_flag("--markdown", options->markdown,
                 "Print the Markdown tables of docs/ (with their marker comments)");
  keys->add_option("--update-docs", options->update_docs,
                   "Write the tables into the marked blocks of DIR/*.md");
  commands.push_back({keys, [options] { return runKeys(*options); }});
}

}  // namespace ugvmav::tools
