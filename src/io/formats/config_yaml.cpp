// The commented YAML of config/ftimu.yaml and config/ftimud.yaml, from the rows:
// every key with its value, and beside it unit, range, rules and meaning.
#include <algorithm>

#include "ftimu/core/config/config.hpp"
#include "ftimu/io/formats/config_reference.hpp"
#include "ftimu/io/formats/setting_text.hpp"

namespace ftimu::io::detail {
namespace {

constexpr std::size_t kWidth = 100;     // the project's column limit
constexpr std::size_t kCommentAt = 30;  // comments start here unless the code is longer

struct YamlWriter {
  std::string& out;
  std::size_t indent;  // of this mapping's keys
  std::string path;    // key path of this mapping, "" or "fdir.accel."
  bool comments = true;
  bool dash = false;  // the next key opens a sequence element ("- key: ...")

  std::string line_start() {
    if (!dash) return std::string(indent, ' ');
    dash = false;
    return std::string(indent - 2, ' ') + "- ";
  }

  void block_comment(std::string_view text) {
    if (!comments || text.empty()) return;
    for (const std::string& l : wrap_words(text, kWidth - indent - 2))
      out += std::string(indent, ' ') + "# " + l + "\n";
  }

  // `code`, then `comment` beside it, wrapped under itself.
  void line(const std::string& code, const std::string& comment) {
    if (!comments || comment.empty()) {
      out += code + "\n";
      return;
    }
    const std::size_t at = std::max(code.size() + 2, kCommentAt);
    const auto lines = wrap_words(comment, kWidth - at - 2);
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const std::string& lead = i == 0 ? code : std::string();
      out += lead + std::string(at - lead.size(), ' ') + "# " + lines[i] + "\n";
    }
  }

  template <class T>
  void leaf(const SettingInfo& info, const T& v) {
    const std::string key = path + std::string(info.key);
    std::string comment = constraint_text<T>(info);
    for (const std::string& rule : rule_notes(key)) comment += (comment.empty() ? "" : ", ") + rule;
    if (info.required()) comment += comment.empty() ? "required" : ", required";
    if (!info.meaning.empty()) {
      if (!comment.empty()) comment += ": ";
      comment += info.meaning;
      if (!comment.ends_with('.')) comment += '.';
    }
    line(line_start() + std::string(info.key) + ": " + value_text(v), comment);
  }

  template <class F, class P>
  void section(const SettingInfo& info, F&& visit, const P& part) {
    if (indent == 0) out += "\n";
    block_comment(info.meaning);
    out += line_start() + std::string(info.key) + ":\n";
    YamlWriter inner{out, indent + 2, path + std::string(info.key) + ".", comments};
    visit(inner, part);
  }

  template <class T>
  void list(const SettingInfo& info, const std::vector<T>& items) {
    block_comment(info.meaning);
    if (items.empty()) {
      out += line_start() + std::string(info.key) + ": []\n";
      return;
    }
    out += line_start() + std::string(info.key) + ":\n";
    for (std::size_t i = 0; i < items.size(); ++i) {
      // The first entry explains every key; the others are the same keys again.
      YamlWriter inner{out, indent + 4, path + std::string(info.key) + "[].", comments && i == 0,
                       true};
      visit_settings(inner, items[i]);
    }
  }
};

// Only the daemon: row of Config (config/ftimud.yaml documents that section alone).
struct DaemonOnly {
  YamlWriter& w;
  template <class T>
  void leaf(const SettingInfo&, const T&) {}
  template <class F, class P>
  void section(const SettingInfo& info, F&& visit, const P& part) {
    if (info.key == "daemon") w.section(info, visit, part);
  }
  template <class T>
  void list(const SettingInfo&, const T&) {}
};

}  // namespace

std::string config_yaml(const Config& values, bool daemon_only, const std::string& header) {
  std::string out = header;
  YamlWriter w{out, 0, ""};
  if (daemon_only) {
    visit_settings(DaemonOnly{w}, values);
  } else {
    visit_settings(w, values);
  }
  return out;
}

}  // namespace ftimu::io::detail
