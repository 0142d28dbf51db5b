// Settings sections of a scene file (`sensors:`, `planner:`, the settings of `robots:`) and the
// one typed key table that every layer uses to read them, range-check its structs' values and
// print its keys (`ugvmav keys`). A key table lists, for each settable key: its dotted name, its
// type, range, unit, one-line doc and the struct field it sets; its default is read from a
// default-constructed struct, so it lives in one place.
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "world/numeric.hpp"

namespace ugvmav::world {

struct Scene;

/// A section of the scene file that a higher layer reads and validates (`sensors:`, `planner:`,
/// the settings of `robots:`): its keys in file order, each with its line, values as written.
struct Settings {
  enum class Kind { Scalar, Map, Other };
  Kind kind = Kind::Map;
  int line = 1;       ///< line of the key that holds this node
  std::string value;  ///< a scalar as written; for Other, how it looks (for messages)
  std::vector<std::pair<std::string, Settings>> entries;  ///< a map's keys in file order
  /// The entry of a map with this key, or nullptr.
  const Settings* find(const std::string& key) const;
  /// Same structure and values (lines are not compared).
  bool operator==(const Settings& other) const;
};

/// The lines that a scene's `--set` overrides were given, numbered after the file's own lines so
/// that a problem found there names the override instead of a line of the file.
struct OverrideLines {
  int first_line = 0;  ///< first line number given to the override
  int last_line = 0;   ///< last line number given to it (a value may span lines)
  std::string option;  ///< the override as named in messages: "--set KEY=VALUE"
};

/// One problem found in a scene file, at a 1-based line of that file; or in a `--set` override of
/// it, with `file` naming the override ("--set KEY=VALUE") and no line (0).
struct SceneDiagnostic {
  std::string file;
  int line = 1;
  std::string message;
  std::string str() const;  ///< "FILE:LINE: message", or "--set KEY=VALUE: message" (line 0)
};

/// Bad scene input: every problem found, unknown keys first, each as FILE:LINE: message (or
/// --set KEY=VALUE: message).
class SceneError : public std::runtime_error {
 public:
  explicit SceneError(std::vector<SceneDiagnostic> diagnostics);
  const std::vector<SceneDiagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<SceneDiagnostic> diagnostics_;
};

/// The diagnostic for a problem at `line`: of `file`, or of the override whose lines hold it
/// (named "--set KEY=VALUE", line 0).
SceneDiagnostic locate(const std::string& file, const std::vector<OverrideLines>& override_lines,
                       int line, const std::string& message);

/// `unknown` then `errors`, each sorted by line (stable), each problem found on a line of an
/// override named by that override ("--set KEY=VALUE", line 0) instead of `file`.
std::vector<SceneDiagnostic> sortAndLocate(std::vector<SceneDiagnostic> unknown,
                                           std::vector<SceneDiagnostic> errors,
                                           const std::vector<OverrideLines>& override_lines);

/// The message for an unknown key `key` under `path` ("" at the top) of a scene file: with
/// "did you mean" for a close known key, else the list of known keys. Shared by every layer
/// that reads a part of a scene file.
std::string unknownKeyMessage(const std::string& path, const std::string& key,
                              const std::vector<std::string>& known);

/// The problems found reading a settings section of a scene (`sensors:`, `planner:`, `robots:`),
/// each at FILE:LINE (or named by the `--set` override whose line it is), reported unknown keys
/// first and each group in line order, the file's lines before the overrides'.
class SettingsDiagnostics {
 public:
  explicit SettingsDiagnostics(const Scene& scene);
  void error(int line, const std::string& message);
  /// Reports each key of `node` that is not in `known` (with a did-you-mean), or `node` not
  /// being a mapping (`path` names it).
  void checkKeys(const Settings& node, const std::string& path,
                 const std::vector<std::string>& known);
  /// Whether an error other than an unknown key was found.
  bool hasErrors() const { return !errors_.empty(); }
  bool empty() const { return unknown_.empty() && errors_.empty(); }
  /// Throws SceneError with everything found, when anything was.
  void throwIfAny() const;

 private:
  std::string file_;
  std::vector<OverrideLines> override_lines_;
  std::vector<SceneDiagnostic> unknown_, errors_;
};


/// How a key's value is written in a scene file and stored in its struct.
enum class KeyType {
  Number,  ///< a finite number, stored as is
  Angle,   ///< degrees in the file (keys end in _deg), radians in the struct
  Count,   ///< a whole number, stored as int
  Flag,    ///< true or false, stored as bool
  Choice,  ///< one word of a list, stored as the enum (or bool) whose value is its index
};

/// The name of a key type as `ugvmav keys` prints it: number, angle, count, flag, choice.
std::string toString(KeyType type);

/// The values a number, angle or count key may take, in the file's units (degrees for an
/// angle): an interval of finite numbers whose ends are closed, open or absent.
struct Range {
  double low = -std::numeric_limits<double>::infinity();
  double high = std::numeric_limits<double>::infinity();
  bool low_open = true;   ///< low itself is outside (always so for an absent end)
  bool high_open = true;  ///< high itself is outside
  static Range closed(double low, double high) { return {low, high, false, false}; }
  static Range closedOpen(double low, double high) { return {low, high, false, true}; }
  static Range openClosed(double low, double high) { return {low, high, true, false}; }
  static Range open(double low, double high) { return {low, high, true, true}; }
  static Range atLeast(double low) { return closedOpen(low, kInfinity); }
  static Range above(double low) { return open(low, kInfinity); }
  static Range below(double high) { return open(-kInfinity, high); }
  static Range any() { return {}; }
  /// Whether `value` is finite and inside.
  bool contains(double value) const;
  /// The same interval with both ends times `factor` (> 0): an angle range in radians.
  Range scaled(double factor) const;
  /// As printed and in messages: "[0, 1]", "(0, 360]", "> 0", ">= 0", "< 1", "any".
  std::string str() const;

 private:
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();
};

/// The part of a key that does not depend on its struct.
struct KeySpec {
  std::string name;  ///< dotted path below its table's root, e.g. "lrf.noise.stddev"
  KeyType type = KeyType::Number;
  Range range;                       ///< number, angle and count keys, file units
  std::string unit;                  ///< file units ("m", "deg", "Hz"; "" for none)
  std::string doc;                   ///< one line: what the key sets
  std::vector<std::string> choices;  ///< Choice: the words, in the order of their stored values
};

/// A key of a table over `Struct`: get and set its field, in struct units (radians for an
/// angle, 0 or 1 for a flag, the index of the word for a choice).
template <class Struct>
struct Key : KeySpec {
  std::function<double(const Struct&)> get;
  std::function<void(Struct&, double)> set;
};

/// The settable keys of a struct, in the order they are documented and checked.
template <class Struct>
using KeyTable = std::vector<Key<Struct>>;

namespace detail {
template <class Field>
double toKeyValue(const Field& field) {
  if constexpr (std::is_enum_v<Field>) {
    return static_cast<double>(static_cast<int>(field));
  } else {
    return static_cast<double>(field);
  }
}
template <class Field>
Field fromKeyValue(double value) {
  if constexpr (std::is_enum_v<Field>) {
    return static_cast<Field>(static_cast<int>(value));
  } else if constexpr (std::is_same_v<Field, bool>) {
    return value != 0.0;
  } else {
    return static_cast<Field>(value);
  }
}
}  // namespace detail

/// Makes the keys of a table over `Struct`. `access` is a lambda `[](auto& s) -> auto& { return
/// s.field; }` naming the field a key sets (also inside a member struct).
template <class Struct>
struct KeyMaker {
  template <class Access>
  static Key<Struct> make(std::string name, KeyType type, Range range, std::string unit,
                          std::string doc, Access access, std::vector<std::string> choices = {}) {
    Key<Struct> key;
    key.name = std::move(name);
    key.type = type;
    key.range = range;
    key.unit = std::move(unit);
    key.doc = std::move(doc);
    key.choices = std::move(choices);
    key.get = [access](const Struct& s) { return detail::toKeyValue(access(s)); };
    key.set = [access](Struct& s, double value) {
      auto& field = access(s);
      field = detail::fromKeyValue<std::decay_t<decltype(field)>>(value);
    };
    return key;
  }
  /// A number in `unit`.
  template <class Access>
  static Key<Struct> number(std::string name, Range range, std::string unit, std::string doc,
                            Access access) {
    return make(std::move(name), KeyType::Number, range, std::move(unit), std::move(doc), access);
  }
  /// An angle: `range` and `unit` in degrees (unit "deg", "deg/s", ...), the field in radians.
  template <class Access>
  static Key<Struct> angle(std::string name, Range range, std::string unit, std::string doc,
                           Access access) {
    return make(std::move(name), KeyType::Angle, range, std::move(unit), std::move(doc), access);
  }
  /// A whole number (an int field).
  template <class Access>
  static Key<Struct> count(std::string name, Range range, std::string doc, Access access) {
    return make(std::move(name), KeyType::Count, range, "", std::move(doc), access);
  }
  /// true or false (a bool field).
  template <class Access>
  static Key<Struct> flag(std::string name, std::string doc, Access access) {
    return make(std::move(name), KeyType::Flag, Range::any(), "", std::move(doc), access);
  }
  /// One of `choices` (an enum or bool field whose values are the indices of the words).
  template <class Access>
  static Key<Struct> choice(std::string name, std::vector<std::string> choices, std::string doc,
                            Access access) {
    return make(std::move(name), KeyType::Choice, Range::any(), "", std::move(doc), access,
                std::move(choices));
  }
};

/// Appends the keys of `inner` (a table over a part of `Outer`, reached by `access`, a lambda
/// like KeyMaker's) to `table`, their names below `prefix` ("" for none).
template <class Outer, class Inner, class Access>
void appendKeys(KeyTable<Outer>& table, const std::string& prefix, const KeyTable<Inner>& inner,
                Access access) {
  for (const Key<Inner>& key : inner) {
    Key<Outer> outer;
    static_cast<KeySpec&>(outer) = key;
    outer.name = prefix.empty() ? key.name : prefix + "." + key.name;
    outer.get = [get = key.get, access](const Outer& s) { return get(access(s)); };
    outer.set = [set = key.set, access](Outer& s, double value) { set(access(s), value); };
    table.push_back(std::move(outer));
  }
}

/// The keys of `table` whose first name part is one of `sections` ("lrf" of "lrf.beams").
template <class Struct>
KeyTable<Struct> keysUnder(const KeyTable<Struct>& table,
                           const std::vector<std::string>& sections) {
  KeyTable<Struct> result;
  for (const Key<Struct>& key : table) {
    const std::string first = key.name.substr(0, key.name.find('.'));
    for (const std::string& section : sections)
      if (first == section) result.push_back(key);
  }
  return result;
}

/// Throws std::invalid_argument "PATH: out of range (VALUE)" when `value` (a number, or an
/// angle in radians for an Angle key) lies outside the key's range; PATH is `where`.key name.
/// The value is printed in file units (degrees for an angle).
void checkKeyRange(const KeySpec& key, double value, const std::string& where);

/// The same check for a struct field that no scene key sets: `path` names it.
void checkRange(const std::string& path, double value, const Range& range);

/// Checks every number, angle and count key of `table` on `value` (the range checks of a
/// struct's validate()); throws at the first out of range.
template <class Struct>
void checkKeyRanges(const KeyTable<Struct>& table, const Struct& value, const std::string& where) {
  for (const Key<Struct>& key : table) checkKeyRange(key, key.get(value), where);
}

/// Reads the keys named by `keys` found below `node` (the section at dotted `path`): checks
/// every mapping on the way for unknown keys (`also_known` lists keys of `node` itself that the
/// caller reads), parses each value by its key's type and range, and calls store(i, value) for
/// keys[i] with the value in struct units. Problems go to `diagnostics` at their lines.
void readKeys(const Settings& node, const std::string& path,
              const std::vector<const KeySpec*>& keys, const std::vector<std::string>& also_known,
              SettingsDiagnostics& diagnostics,
              const std::function<void(std::size_t, double)>& store);

/// readKeys for a key table: sets the fields of `target` that the section names.
template <class Struct>
void readKeyTable(const Settings& node, const std::string& path, const KeyTable<Struct>& table,
                  Struct& target, SettingsDiagnostics& diagnostics,
                  const std::vector<std::string>& also_known = {}) {
  std::vector<const KeySpec*> specs;
  for (const Key<Struct>& key : table) specs.push_back(&key);
  readKeys(node, path, specs, also_known, diagnostics,
           [&](std::size_t index, double value) { table[index].set(target, value); });
}

/// One key as `ugvmav keys` prints it.
struct KeyDescription {
  std::string path;           ///< full dotted path in a scene file, e.g. "sensors.lrf.beams"
  std::string type;           ///< number, angle, count, flag, or the choices "a | b"
  std::string range;          ///< Range::str(), "" for a flag or choice
  std::string unit;           ///< file units
  std::string default_value;  ///< as written in a scene file
  std::string doc;
};

/// The text of a key's value `value` (struct units) as written in a scene file.
std::string keyValueText(const KeySpec& key, double value);

/// The keys of `table` below `prefix`, with the defaults of `defaults`.
template <class Struct>
std::vector<KeyDescription> describeKeys(const KeyTable<Struct>& table, const std::string& prefix,
                                         const Struct& defaults = {}) {
  std::vector<KeyDescription> result;
  for (const Key<Struct>& key : table) {
    KeyDescription description;
    description.path = prefix.empty() ? key.name : prefix + "." + key.name;
    if (key.type == KeyType::Choice) {
      for (const std::string& word : key.choices)
        description.type += (description.type.empty() ? "" : " | ") + word;
    } else {
      description.type = toString(key.type);
    }
    if (key.type != KeyType::Flag && key.type != KeyType::Choice)
      description.range = key.range.str();
    description.unit = key.unit;
    description.default_value = keyValueText(key, key.get(defaults));
    description.doc = key.doc;
    result.push_back(std::move(description));
  }
  return result;
}

}  // namespace ugvmav::world
