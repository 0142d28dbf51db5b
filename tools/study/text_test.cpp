// Unit tests of the study text helpers: files, log tails, CSV fields, shell words.
#include "tools/study/text.hpp"

#include <unistd.h>

#include <catch2/catch.hpp>
#include <fstream>

namespace {

using namespace ugvmav::tools::study;

TEST_CASE("lastLines keeps the last lines without the trailing newlines") {
  CHECK(lastLines("a\nb\nc\n", 2) == "b\nc");
  CHECK(lastLines("a\nb\nc\n\n\n", 1) == "c");
  CHECK(lastLines("a\nb\nc", 5) == "a\nb\nc");
  CHECK(lastLines("", 3).empty());
  CHECK(lastLines("only", 1) == "only");
}

TEST_CASE("csvField quotes only fields with commas, quotes or newlines") {
  CHECK(csvField("office_1.yaml") == "office_1.yaml");
  CHECK(csvField("").empty());
  CHECK(csvField("a,b") == "\"a,b\"");
  CHECK(csvField("say \"hi\"") == "\"say \"\"hi\"\"\"");
  CHECK(csvField("two\nlines") == "\"two\nlines\"");
}

TEST_CASE("shellQuote leaves safe words and single-quotes the rest") {
  CHECK(shellQuote("/out/runs/0123abcd") == "/out/runs/0123abcd");
  CHECK(shellQuote("planner.replan=on_arrival") == "planner.replan=on_arrival");
  CHECK(shellQuote("") == "''");
  CHECK(shellQuote("robots=[{name: ugv1}]") == "'robots=[{name: ugv1}]'");
  CHECK(shellQuote("it's") == "'it'\\''s'");
  CHECK(shellQuote("$HOME") == "'$HOME'");
}

TEST_CASE("readText reads a whole file and gives nothing for a missing one") {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("ugvmav_text_test_" + std::to_string(::getpid()));
  {
    std::ofstream stream(file, std::ios::binary);
    stream << "line 1\nline 2\n";
  }
  CHECK(readText(file) == "line 1\nline 2\n");
  std::filesystem::remove(file);
  CHECK(readText(file).empty());
}

}  // namespace
