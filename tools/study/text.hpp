// Text helpers of studies: whole files, the last lines of a log, CSV fields and POSIX shell
// words.
#pragma once

#include <filesystem>
#include <string>

namespace ugvmav::tools::study {

/// The bytes of a file ("" when it cannot be read).
std::string readText(const std::filesystem::path& file);

/// The last `count` lines of text, without the trailing newlines.
std::string lastLines(const std::string& text, int count);

/// A CSV field: the text as it is, or double-quoted (inner quotes doubled) when it holds a
/// comma, a quote or a newline.
std::string csvField(const std::string& text);

/// A POSIX shell word: the text as it is when plainly safe, else single-quoted.
std::string shellQuote(const std::string& word);

}  // namespace ugvmav::tools::study
