#include "ftimu/io/formats/setting_text.hpp"

#include "ftimu/core/config/setting_checks.hpp"

namespace ftimu::io {

std::string real_text(double v) {
  std::string s = shortest_number(v);
  if (s.find_first_of(".eni") == std::string::npos) s += ".0";  // not 1e-05, inf, nan
  return s;
}

std::string yaml_string(std::string_view s) {
  // Plain only where no YAML reader could take it for anything but this string.
  const bool plain = !s.empty() &&
                     s.find_first_of(":#[]{},&*!|>'\"%@` ") == std::string_view::npos &&
                     s != "true" && s != "false" && s != "null" && s != "~";
  if (plain) return std::string(s);
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::vector<std::string> wrap_words(std::string_view text, std::size_t width) {
  std::vector<std::string> lines;
  std::string line;
  std::size_t at = 0;
  while (at < text.size()) {
    while (at < text.size() && text[at] == ' ') ++at;
    const std::size_t end = std::min(text.find(' ', at), text.size());
    if (end == at) break;
    const std::string_view word = text.substr(at, end - at);
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      lines.push_back(line);
      line.clear();
    }
    if (!line.empty()) line += ' ';
    line += word;
    at = end;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

}  // namespace ftimu::io
