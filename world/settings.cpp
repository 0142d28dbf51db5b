#include "world/settings.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <optional>

#include "world/scene.hpp"

namespace ugvmav::world {
namespace {

// Restricted Damerau-Levenshtein distance, for "did you mean" suggestions.
std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

std::string join(const std::vector<std::string>& words, const std::string& separator) {
  std::string result;
  for (const auto& word : words) result += (result.empty() ? "" : separator) + word;
  return result;
}

std::string joinDiagnostics(const std::vector<SceneDiagnostic>& diagnostics) {
  std::string text;
  for (const auto& diagnostic : diagnostics) text += (text.empty() ? "" : "\n") + diagnostic.str();
  return text;
}

// A number as printed in ranges and defaults: whole numbers in full, others as "{:g}".
std::string numberText(double value) {
  if (value == std::floor(value) && std::abs(value) < 1e15) return fmt::format("{:.0f}", value);
  return fmt::format("{:g}", value);
}

// The range error of a key read from a file: "must lie in [a, b]", "must be > 0".
std::string rangeMessage(const Range& range) {
  const bool low = std::isfinite(range.low), high = std::isfinite(range.high);
  return (low && high ? "must lie in " : "must be ") + range.str();
}

// Parses the scalar `node` of a key; a problem goes to `diagnostics`.
std::optional<double> parseValue(const KeySpec& key, const Settings& node, const std::string& path,
                                 SettingsDiagnostics& diagnostics) {
  const bool scalar = node.kind == Settings::Kind::Scalar;
  switch (key.type) {
    case KeyType::Flag:
      if (scalar) {
        try {
          return YAML::Node(node.value).as<bool>() ? 1.0 : 0.0;
        } catch (const YAML::Exception&) {
        }
      }
      diagnostics.error(node.line, path + ": must be true or false (" + node.value + ")");
      return std::nullopt;
    case KeyType::Choice: {
      const auto found = std::find(key.choices.begin(), key.choices.end(), node.value);
      if (scalar && found != key.choices.end())
        return static_cast<double>(found - key.choices.begin());
      diagnostics.error(node.line, fmt::format("{}: must be {} ({})", path,
                                               join(key.choices, " or "), node.value));
      return std::nullopt;
    }
    case KeyType::Number:
    case KeyType::Angle:
    case KeyType::Count:
      break;
  }
  double value = 0.0;
  bool ok = scalar;
  if (ok) {
    try {
      value = YAML::Node(node.value).as<double>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
  }
  if (!ok) {
    diagnostics.error(node.line, path + ": must be a number (" + node.value + ")");
    return std::nullopt;
  }
  if (!std::isfinite(value)) {
    diagnostics.error(node.line, path + ": must be finite (" + node.value + ")");
    return std::nullopt;
  }
  if (key.type == KeyType::Count && value != std::floor(value)) {
    diagnostics.error(node.line, path + ": must be a whole number (" + node.value + ")");
    return std::nullopt;
  }
  if (!key.range.contains(value)) {
    diagnostics.error(node.line,
                      fmt::format("{}: {} ({})", path, rangeMessage(key.range), node.value));
    return std::nullopt;
  }
  return key.type == KeyType::Angle ? value * kRadiansPerDegree : value;
}

// A key of readKeys with the part of its name not yet walked.
struct Pending {
  std::size_t index;
  std::string rest;
};

void walk(const Settings& node, const std::string& path, const std::vector<const KeySpec*>& keys,
          const std::vector<Pending>& pending, const std::vector<std::string>& also_known,
          SettingsDiagnostics& diagnostics,
          const std::function<void(std::size_t, double)>& store) {
  std::vector<std::string> known;
  for (const Pending& key : pending) {
    const std::string first = key.rest.substr(0, key.rest.find('.'));
    if (std::find(known.begin(), known.end(), first) == known.end()) known.push_back(first);
  }
  const std::size_t own = known.size();
  known.insert(known.end(), also_known.begin(), also_known.end());
  diagnostics.checkKeys(node, path, known);
  if (node.kind != Settings::Kind::Map) return;
  for (std::size_t k = 0; k < own; ++k) {
    const std::string& part = known[k];
    const Settings* child = node.find(part);
    if (child == nullptr) continue;
    const std::string child_path = path + "." + part;
    std::vector<Pending> below;
    for (const Pending& key : pending) {
      if (key.rest == part) {
        if (const auto value = parseValue(*keys[key.index], *child, child_path, diagnostics))
          store(key.index, *value);
      } else if (key.rest.compare(0, part.size() + 1, part + ".") == 0) {
        below.push_back({key.index, key.rest.substr(part.size() + 1)});
      }
    }
    if (!below.empty()) walk(*child, child_path, keys, below, {}, diagnostics, store);
  }
}

}  // namespace

const Settings* Settings::find(const std::string& key) const {
  for (const auto& [name, node] : entries) {
    if (name == key) return &node;
  }
  return nullptr;
}

bool Settings::operator==(const Settings& other) const {
  return kind == other.kind && value == other.value && entries == other.entries;
}

std::string SceneDiagnostic::str() const {
  if (line <= 0) return file + ": " + message;
  return file + ":" + std::to_string(line) + ": " + message;
}

SceneError::SceneError(std::vector<SceneDiagnostic> diagnostics)
    : std::runtime_error(joinDiagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

SceneDiagnostic locate(const std::string& file, const std::vector<OverrideLines>& override_lines,
                       int line, const std::string& message) {
  for (const OverrideLines& lines : override_lines) {
    if (line >= lines.first_line && line <= lines.last_line) return {lines.option, 0, message};
  }
  return {file, line, message};
}

std::vector<SceneDiagnostic> sortAndLocate(std::vector<SceneDiagnostic> unknown,
                                           std::vector<SceneDiagnostic> errors,
                                           const std::vector<OverrideLines>& override_lines) {
  auto by_line = [](const SceneDiagnostic& a, const SceneDiagnostic& b) { return a.line < b.line; };
  std::stable_sort(unknown.begin(), unknown.end(), by_line);
  std::stable_sort(errors.begin(), errors.end(), by_line);
  unknown.insert(unknown.end(), errors.begin(), errors.end());
  for (SceneDiagnostic& diagnostic : unknown)
    diagnostic = locate(diagnostic.file, override_lines, diagnostic.line, diagnostic.message);
  return unknown;
}

std::string unknownKeyMessage(const std::string& path, const std::string& key,
                              const std::vector<std::string>& known) {
  auto qualified = [&](const std::string& name) { return path.empty() ? name : path + "." + name; };
  std::string best;
  std::size_t best_distance = std::string::npos;
  for (const std::string& candidate : known) {
    const std::size_t distance = editDistance(key, candidate);
    if (distance < best_distance) best_distance = distance, best = candidate;
  }
  if (best_distance <= std::max<std::size_t>(2, key.size() / 3)) {
    return fmt::format("unknown key '{}' (did you mean '{}'?)", qualified(key), qualified(best));
  }
  if (known.empty())
    return fmt::format("unknown key '{}' ({} takes no keys yet)", qualified(key), path);
  return fmt::format("unknown key '{}' (known keys: {})", qualified(key), join(known, ", "));
}

SettingsDiagnostics::SettingsDiagnostics(const Scene& scene)
    : file_(scene.source_file.string()), override_lines_(scene.override_lines) {
  if (file_.empty()) file_ = scene.name + ".yaml";
}

void SettingsDiagnostics::error(int line, const std::string& message) {
  errors_.push_back({file_, line, message});
}

void SettingsDiagnostics::checkKeys(const Settings& node, const std::string& path,
                                    const std::vector<std::string>& known) {
  if (node.kind != Settings::Kind::Map) {
    error(node.line, path + ": must be a mapping (" + node.value + ")");
    return;
  }
  for (const auto& [key, child] : node.entries) {
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    unknown_.push_back({file_, child.line, unknownKeyMessage(path, key, known)});
  }
}

void SettingsDiagnostics::throwIfAny() const {
  if (empty()) return;
  throw SceneError(sortAndLocate(unknown_, errors_, override_lines_));
}

std::string toString(KeyType type) {
  switch (type) {
    case KeyType::Number:
      return "number";
    case KeyType::Angle:
      return "angle";
    case KeyType::Count:
      return "count";
    case KeyType::Flag:
      return "flag";
    case KeyType::Choice:
      return "choice";
  }
  return "?";
}

bool Range::contains(double value) const {
  if (!std::isfinite(value)) return false;
  const bool above_low = low_open ? value > low : value >= low;
  const bool below_high = high_open ? value < high : value <= high;
  return above_low && below_high;
}

Range Range::scaled(double factor) const {
  return {low * factor, high * factor, low_open, high_open};
}

std::string Range::str() const {
  const bool has_low = std::isfinite(low), has_high = std::isfinite(high);
  if (has_low && has_high) {
    return fmt::format("{}{}, {}{}", low_open ? "(" : "[", numberText(low), numberText(high),
                       high_open ? ")" : "]");
  }
  if (has_low) return fmt::format("{} {}", low_open ? ">" : ">=", numberText(low));
  if (has_high) return fmt::format("{} {}", high_open ? "<" : "<=", numberText(high));
  return "any";
}

void checkKeyRange(const KeySpec& key, double value, const std::string& where) {
  if (key.type == KeyType::Flag || key.type == KeyType::Choice) return;
  const bool angle = key.type == KeyType::Angle;
  const Range range = angle ? key.range.scaled(kRadiansPerDegree) : key.range;
  if (range.contains(value)) return;
  throw std::invalid_argument(fmt::format("{}.{}: out of range ({:g})", where, key.name,
                                          angle ? value * 180.0 / M_PI : value));
}

void checkRange(const std::string& path, double value, const Range& range) {
  if (!range.contains(value))
    throw std::invalid_argument(fmt::format("{}: out of range ({:g})", path, value));
}

void readKeys(const Settings& node, const std::string& path,
              const std::vector<const KeySpec*>& keys, const std::vector<std::string>& also_known,
              SettingsDiagnostics& diagnostics,
              const std::function<void(std::size_t, double)>& store) {
  std::vector<Pending> pending;
  for (std::size_t i = 0; i < keys.size(); ++i) pending.push_back({i, keys[i]->name});
  walk(node, path, keys, pending, also_known, diagnostics, store);
}

std::string keyValueText(const KeySpec& key, double value) {
  switch (key.type) {
    case KeyType::Flag:
      return value != 0.0 ? "true" : "false";
    case KeyType::Choice: {
      const auto index = static_cast<std::size_t>(value);
      return index < key.choices.size() ? key.choices[index] : "?";
    }
    case KeyType::Angle:
      return numberText(value * 180.0 / M_PI);
    case KeyType::Count:
    case KeyType::Number:
      break;
  }
  return numberText(value);
}

}  // namespace ugvmav::world
