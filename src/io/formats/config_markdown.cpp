// docs/CONFIG.md from the rows: one table per section of the file, every key with
// default, unit, range, reload behaviour and meaning, then the rules between keys.
#include "ftimu/core/config/config.hpp"
#include "ftimu/io/formats/config_reference.hpp"
#include "ftimu/io/formats/setting_text.hpp"

namespace ftimu::io::detail {
namespace {

// Markdown table cells: a '|' (|M_E|, "a | b") would end the cell.
std::string cell(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

struct MarkdownWriter {
  std::string& notes;  // the nested sections of this top-level section
  std::string& rows;   // its table
  std::string path;

  template <class T>
  void leaf(const SettingInfo& info, const T& v) {
    const std::string key = path + std::string(info.key);
    std::string range = admitted_text<T>(info);
    for (const std::string& rule : rule_notes(key)) range += (range.empty() ? "" : ", ") + rule;
    const std::string def =
        info.required() ? "(required)" : std::string("`").append(value_text(v)) + "`";
    rows += "| `" + key + "` | " + cell(def) + " | " + cell(info.unit) + " | " + cell(range) +
            " | " + (info.live() ? "live" : "restart") + " | " + cell(info.meaning) + " |\n";
  }

  template <class F, class P>
  void section(const SettingInfo& info, F&& visit, const P& part) {
    const std::string key = path + std::string(info.key);
    notes += "- `" + key + "`: ";
    notes += info.meaning;
    notes += "\n";
    MarkdownWriter inner{notes, rows, key + "."};
    visit(inner, part);
  }

  template <class T>
  void list(const SettingInfo& info, const std::vector<T>& items) {
    const std::string key = path + std::string(info.key);
    notes += "- `" + key + "[]`: a sequence of mappings, default `" +
             (items.empty() ? std::string("[]") : std::to_string(items.size()) + " entry") + "` (" +
             (info.live() ? "live" : "restart") + "). " + std::string(info.meaning) + "\n";
    MarkdownWriter inner{notes, rows, key + "[]."};
    const T first = items.empty() ? T{} : items.front();
    visit_settings(inner, first);
  }
};

// The top-level sections, one heading and table each.
struct SectionWriter {
  std::string& out;

  template <class T>
  void leaf(const SettingInfo&, const T&) {}
  template <class T>
  void list(const SettingInfo&, const T&) {}
  template <class F, class P>
  void section(const SettingInfo& info, F&& visit, const P& part) {
    std::string notes, rows;
    MarkdownWriter inner{notes, rows, std::string(info.key) + "."};
    visit(inner, part);
    out += "\n## `";
    out += info.key;
    out += ":`\n\n";
    for (const std::string& l : wrap_words(info.meaning, 90)) out += l + "\n";
    if (!notes.empty()) out += "\n" + notes;
    out += "\n| Key | Default | Unit | Range | Reload | Meaning |\n|---|---|---|---|---|---|\n";
    out += rows;
  }
};

constexpr const char* kIntro = R"(# Configuration reference

Generated from the rows of `include/ftimu/core/*/*_config.hpp` by `ftimu-config
--write .`; do not edit (a test fails when this file and the rows disagree).
`config/ftimu.yaml` (every key at its default) and `config/ftimud.yaml` (a real
two-IMU installation) are generated from the same rows.

Every key of a file is checked: an unknown or misspelt key, a wrong type, a value
outside its range or a broken rule between keys is an error naming
`file:line:col` and the key path, and every error of a file is reported at once.
`ftimud --config FILE --check-config` and `ftimu-replay --check-config FILE`
check a file (exit 78 on error). An absent key keeps its default.

**Reload.** On SIGHUP (`systemctl reload ftimud`) the daemon reads and checks the
file again; on any error the running configuration stays and every error is
logged. Keys marked *live* are applied at once; a *restart* key that changed is
named in the log and waits for the next start.

**Adding a tunable** is one row in its section's list (e.g.
`FTIMU_LINK_FDIR_SETTINGS` in `fdir_config.hpp`): type, key, unit, range, reload,
meaning, default. The row declares the struct field; validation, the YAML key,
the reload diff and this reference follow. Then regenerate the shipped files
(`build/release/ftimu-config --write .`) and use the field. A relation between
two keys is a `SettingRule` beside the section's validate().
)";

}  // namespace

std::string config_markdown() {
  std::string out = kIntro;
  const Config defaults;
  visit_settings(SectionWriter{out}, defaults);
  out += "\n## Rules between keys\n\n";
  out += "Checked after the ranges; a broken rule is reported at the first key.\n\n";
  auto rules = [&](const std::string& prefix, std::span<const SettingRule> list) {
    for (const SettingRule& r : list)
      out += "- `" + prefix + std::string(r.key) + "` " +
             (r.relation == SettingRule::Relation::kNotAbove ? "<=" : ">") + " `" + prefix +
             std::string(r.other) + "`: " + std::string(r.why) + ".\n";
  };
  rules("filter.", filter_rules());
  rules("fdir.", fdir_rules());
  rules("daemon.", daemon_rules());
  rules("", config_rules());
  out +=
      "\nBeside these, `daemon_config.cpp` checks what no row can express: IPv4 addresses,\n"
      "the number of devices for the mode, duplicate device paths, output endpoints and CPU\n"
      "numbers, the MAVLink message names, the log level, and that the MAVLink output has an\n"
      "endpoint of its own.\n";
  return out;
}

}  // namespace ftimu::io::detail
