// Mutation tests of bad input: seeded random mutations of a valid allocation instance, scene file
// and study plan, each fed to the command that reads it. Every mutant must be accepted (exit 0)
// or refused the way bad input is (exit 2, one message per problem naming the file, nothing
// written): never a crash, a hang, exit 1, or a library's own exception text.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>

#include "tests/test_support.hpp"

namespace fs = std::filesystem;

namespace {

using test_support::CommandResult;
using test_support::readFile;
using test_support::TemporaryDirectory;
using test_support::ugvmav;

const fs::path kSource = UGVMAV_SOURCE_DIR;

void writeFile(const fs::path& file, const std::string& text) {
  std::ofstream stream(file, std::ios::binary);
  stream << text;
}

// Every JSON pointer of `value` (the root included), depth first.
void pointersOf(const nlohmann::json& value, const nlohmann::json::json_pointer& here,
                std::vector<nlohmann::json::json_pointer>& out) {
  out.push_back(here);
  if (value.is_object()) {
    for (auto it = value.begin(); it != value.end(); ++it) pointersOf(*it, here / it.key(), out);
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) pointersOf(value[i], here / i, out);
  }
}

// One random change of a JSON document: a value replaced by one of another shape, a key or an
// element removed, an element repeated.
nlohmann::json mutateJson(nlohmann::json document, std::mt19937& random) {
  std::vector<nlohmann::json::json_pointer> pointers;
  pointersOf(document, nlohmann::json::json_pointer(), pointers);
  const nlohmann::json::json_pointer pointer = pointers[random() % pointers.size()];
  static const std::vector<nlohmann::json> kReplacements = {nullptr,
                                                            0,
                                                            -1,
                                                            1e308,
                                                            2.5,
                                                            -1e9,
                                                            "x",
                                                            "",
                                                            true,
                                                            nlohmann::json::array(),
                                                            {1, 2},
                                                            {"a"},
                                                            nlohmann::json::object(),
                                                            {{"a", 1}},
                                                            {{"name", "u"}},
                                                            {1, 2, 3, 4, 5, 6},
                                                            1e-300,
                                                            4294967296.0,
                                                            9223372036854775807LL};
  const unsigned action = random() % 4;
  if (action == 0 && !pointer.empty()) {
    nlohmann::json& parent = document[pointer.parent_pointer()];
    const std::string last = pointer.back();
    if (parent.is_object()) {
      parent.erase(last);
    } else if (parent.is_array()) {
      parent.erase(parent.begin() + std::stol(last));
    }
    return document;
  }
  if (action == 1 && !pointer.empty()) {
    nlohmann::json& parent = document[pointer.parent_pointer()];
    if (parent.is_array()) {
      parent.push_back(document[pointer]);
      return document;
    }
  }
  document[pointer] = kReplacements[random() % kReplacements.size()];
  return document;
}

// One random change of a YAML text, line by line: a line removed, repeated, cut short or
// re-indented, a number or a word replaced by a value of another kind.
std::string mutateYaml(const std::string& text, std::mt19937& random) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) lines.push_back(line);
  std::size_t index = random() % lines.size();
  for (int tries = 0; tries < 20 && (lines[index].empty() || lines[index][0] == '#'); ++tries)
    index = random() % lines.size();
  std::string& line = lines[index];
  static const std::vector<std::string> kValues = {
      "-1", "0", "1e9", "nan", ".inf", "abc", "[1, 2]", "{a: 1}", "true", "\"\"", "~", "[]", "1.5"};
  switch (random() % 7) {
    case 0:
      lines.erase(lines.begin() + static_cast<long>(index));
      break;
    case 1:
      lines.insert(lines.begin() + static_cast<long>(index), line);
      break;
    case 2:
      line = line.substr(0, random() % (line.size() + 1));
      break;
    case 3:
      line = "  " + line;
      break;
    case 4:
    case 5: {
      // Replace the n-th number in the line.
      const std::regex number("-?[0-9]+(\\.[0-9]+)?");
      std::vector<std::pair<std::size_t, std::size_t>> spans;
      for (auto it = std::sregex_iterator(line.begin(), line.end(), number);
           it != std::sregex_iterator(); ++it)
        spans.emplace_back(static_cast<std::size_t>(it->position()),
                           static_cast<std::size_t>(it->length()));
      if (spans.empty()) {
        line += " " + kValues[random() % kValues.size()];
        break;
      }
      const auto [start, length] = spans[random() % spans.size()];
      line.replace(start, length, kValues[random() % kValues.size()]);
      break;
    }
    default: {
      // Replace the value after the first colon.
      const std::size_t colon = line.find(':');
      if (colon == std::string::npos) {
        line = kValues[random() % kValues.size()];
      } else {
        line = line.substr(0, colon + 1) + " " + kValues[random() % kValues.size()];
      }
      break;
    }
  }
  std::string result;
  for (const std::string& kept : lines) result += kept + "\n";
  return result;
}

std::vector<std::string> linesOf(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) lines.push_back(line);
  return lines;
}

// A refused mutant: exit 2, no library text, every line of stderr names `file` first (after the
// command's own "ugvmav: " where it puts one).
void checkRefusal(const CommandResult& result, const std::string& file) {
  CHECK(result.exit_code == 2);
  CHECK(result.err.find("exception") == std::string::npos);
  CHECK(result.err.find("terminate") == std::string::npos);
  const std::vector<std::string> lines = linesOf(result.err);
  CHECK(!lines.empty());
  for (std::string line : lines) {
    if (line.rfind("ugvmav: ", 0) == 0) line = line.substr(8);
    CHECK_THAT(line, Catch::StartsWith(file + ":"));
  }
}

}  // namespace

TEST_CASE("mutated instance files are solved or refused with one message naming the file") {
  const nlohmann::json original =
      nlohmann::json::parse(readFile(kSource / "tests/instances/small.json"));
  TemporaryDirectory directory;
  std::mt19937 random(18);
  int refused = 0;
  for (int i = 0; i < 100; ++i) {
    const nlohmann::json mutant = mutateJson(original, random);
    const fs::path file = directory.path / ("instance_" + std::to_string(i) + ".json");
    writeFile(file, mutant.dump(1));
    const CommandResult result = ugvmav("allocate '" + file.string() + "'");
    INFO("mutant " << i << ": " << mutant.dump());
    INFO(result.err);
    REQUIRE((result.exit_code == 0 || result.exit_code == 2));
    if (result.exit_code == 2) {
      ++refused;
      checkRefusal(result, file.string());
      CHECK(linesOf(result.err).size() == 1);
    } else {
      CHECK(nlohmann::json::parse(result.out).contains("assignment"));
    }
  }
  // The mutations are made to break the file: most must be refused.
  CHECK(refused > 50);
}

TEST_CASE("mutated scene files check clean or give FILE:LINE messages, exit 2") {
  const std::string original = readFile(kSource / "assets/scenes/office_1.yaml");
  TemporaryDirectory directory;
  std::mt19937 random(1818);
  int refused = 0;
  for (int i = 0; i < 60; ++i) {
    const std::string mutant = mutateYaml(original, random);
    const fs::path file = directory.path / ("scene_" + std::to_string(i) + ".yaml");
    writeFile(file, mutant);
    const CommandResult result = ugvmav("check '" + file.string() + "'");
    INFO("mutant " << i);
    INFO(result.err);
    REQUIRE((result.exit_code == 0 || result.exit_code == 2));
    if (result.exit_code == 2) {
      ++refused;
      checkRefusal(result, file.string());
      for (const std::string& line : linesOf(result.err))
        CHECK(std::regex_search(line, std::regex("^[^:]+:[0-9]+: .+")));
      CHECK(result.out.empty());
    }
  }
  CHECK(refused > 12);
}

TEST_CASE("mutated study plans are accepted or refused naming PLAN:LINE, nothing written") {
  std::string original = readFile(kSource / "assets/studies/paper_quick.yaml");
  // The mutants live elsewhere: the plan's scene path becomes absolute.
  original = std::regex_replace(original, std::regex("\\.\\./scenes/office_1\\.yaml"),
                                (kSource / "assets/scenes/office_1.yaml").string());
  TemporaryDirectory directory;
  std::mt19937 random(181818);
  int refused = 0;
  for (int i = 0; i < 40; ++i) {
    const std::string mutant = mutateYaml(original, random);
    const fs::path file = directory.path / ("plan_" + std::to_string(i) + ".yaml");
    const fs::path out = directory.path / ("study_" + std::to_string(i));
    const fs::path jobs = directory.path / ("jobs_" + std::to_string(i) + ".txt");
    writeFile(file, mutant);
    const CommandResult result = ugvmav("study '" + file.string() + "' --quiet --out '" +
                                        out.string() + "' --emit-jobs '" + jobs.string() + "'");
    INFO("mutant " << i << ":\n" << mutant);
    INFO(result.err);
    REQUIRE((result.exit_code == 0 || result.exit_code == 2));
    if (result.exit_code == 2) {
      ++refused;
      checkRefusal(result, file.string());
      CHECK(!fs::exists(out));
      CHECK(!fs::exists(jobs));
    } else {
      CHECK(fs::exists(jobs));
    }
  }
  CHECK(refused > 6);
}
