// Plain text for the terminal: long lines wrapped at word boundaries, with a hanging indent.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace quadtune {

/// The width the terminal text of the commands is wrapped at (a line may be longer only when a
/// single word, a path say, is).
inline constexpr std::size_t kTerminalWidth = 100;

/// `text` (one logical line: its '\n's are read as spaces) as lines of at most `width`
/// characters, broken at spaces: the first starts with `first_indent`, the others with
/// `indent`. A word longer than the room on a line gets a line of its own, unbroken. Each line
/// ends with '\n'; an empty text gives `first_indent` and '\n'.
[[nodiscard]] inline std::string WrapText(const std::string& text, const std::string& first_indent,
                                          const std::string& indent, std::size_t width = kTerminalWidth) {
  std::vector<std::string> words;
  std::string word;
  for (char c : text) {
    if (c == ' ' || c == '\n') {
      if (!word.empty()) words.push_back(word);
      word.clear();
    } else {
      word += c;
    }
  }
  if (!word.empty()) words.push_back(word);
  std::string out, line = first_indent;
  bool line_has_word = false;
  for (const std::string& w : words) {
    if (line_has_word && line.size() + 1 + w.size() > width) {
      out += line + "\n";
      line = indent;
      line_has_word = false;
    }
    if (line_has_word) line += ' ';
    line += w;
    line_has_word = true;
  }
  return out + line + "\n";
}

/// Every line of `text` wrapped as WrapText does, each continued with its own leading blanks
/// and `extra` more: a summary stays a summary, and no line is wider than `width` unless a single
/// word is.
[[nodiscard]] inline std::string WrapLines(const std::string& text, const std::string& extra = "  ",
                                           std::size_t width = kTerminalWidth) {
  std::string out;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    const std::size_t lead = line.find_first_not_of(' ');
    if (lead == std::string::npos || line.size() <= width) {
      out += line + "\n";
    } else {
      const std::string indent(lead, ' ');
      out += WrapText(line.substr(lead), indent, indent + extra, width);
    }
    start = end + 1;
  }
  return out;
}

}  // namespace quadtune
