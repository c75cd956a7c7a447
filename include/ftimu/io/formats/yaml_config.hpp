// Strict binding of a YAML document onto typed config structs.
//
// Why strict: a misspelt key that silently keeps its default is the classic way a
// tuned value never reaches the vehicle. So every problem is an error, all of them
// are collected (not first-only), and each names its place in the file:
//
//   ftimu.yaml:12:3: filter.gyro_noise_densty: unknown key (did you mean 'gyro_noise_density'?)
//
// Defaults live in the structs: an absent optional key leaves the field untouched.
// Range checks live in core (validate()); Binder::check() maps their key paths back
// onto the marks of the YAML nodes. Key paths are dotted, with [i] for sequence
// elements: "filter.unscented.alpha", "devices[1].port".
//
//   Config cfg = bind_document<Config>(YamlDocument::from_file(path),
//       [](MapBinder& root, Config& c) {
//         root.section("filter", [&](MapBinder& f) {
//           f.field("gravity", c.filter.gravity);
//           f.section("unscented", [&](MapBinder& u) { u.field("alpha", c.filter.unscented.alpha);
//           });
//         });
//       },
//       [](const Config& c) { return validate(c); });
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "ftimu/core/estimation/filter_config.hpp"  // ConfigIssue

namespace ftimu::io {

// One problem in a configuration file.
struct ConfigDiagnostic {
  std::string file;
  int line = 0;          // 1-based; 0 when the problem concerns the whole file
  int col = 0;           // 1-based
  std::string key_path;  // empty when no key is involved (YAML syntax error)
  std::string message;

  // "file:line:col: key.path: message"; the parts that are unknown are left out.
  std::string to_string() const;
};

// Every problem found in a configuration; what() lists them one per line, in file
// order, and is the text that `--check-config` prints.
class ConfigError : public std::runtime_error {
 public:
  static constexpr int exit_code = 78;  // EX_CONFIG of sysexits.h: tools exit with it.

  explicit ConfigError(std::vector<ConfigDiagnostic> diagnostics);
  const std::vector<ConfigDiagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<ConfigDiagnostic> diagnostics_;
};

// Collects diagnostics while a document is bound.
class Diagnostics {
 public:
  void add(ConfigDiagnostic d) { list_.push_back(std::move(d)); }
  bool empty() const { return list_.empty(); }
  std::size_t size() const { return list_.size(); }
  const std::vector<ConfigDiagnostic>& list() const { return list_; }
  // Throws ConfigError with everything collected (sorted by position), if anything.
  void throw_if_any() const;

 private:
  std::vector<ConfigDiagnostic> list_;
};

// One parsed YAML document. Both loaders throw ConfigError (unreadable file, syntax
// error with line:col, more than one document). An empty file is an empty document.
class YamlDocument {
 public:
  static YamlDocument from_file(const std::string& path);
  // `name` is what diagnostics call the file (e.g. "<command line>" or a test name).
  static YamlDocument from_string(const std::string& text, const std::string& name);

  const std::string& name() const { return name_; }
  const YAML::Node& root() const { return root_; }

 private:
  YamlDocument(std::string name, YAML::Node root) : name_(std::move(name)), root_(root) {}
  std::string name_;
  YAML::Node root_;
};

enum class Presence { optional, required };

// Allowed spellings of an enum-valued key, e.g. {{"ukf", Mode::ukf}, {"ekf", Mode::ekf}}.
template <class E>
using Choices = std::vector<std::pair<std::string, E>>;

struct BindContext;  // shared state of one Binder (defined in yaml_config.cpp)

// Binds the keys of one YAML mapping. Each field()/section()/sequence() call names
// a key this mapping may hold; once the bind callback returns, every key that no
// call named is reported as unknown. All return whether the key was present and
// bound without error; on any error the target keeps its previous value.
class MapBinder {
 public:
  static constexpr Presence optional = Presence::optional;
  static constexpr Presence required = Presence::required;

  const std::string& path() const { return path_; }
  bool has(const std::string& key) const { return find(key) != nullptr; }

  // Numbers accept YAML 1.2 plain scalars (1, -2.5e-3, .inf, .nan); integers are
  // whole numbers only (decimal, 0x.., 0o..); bools are true/false only (not yes/no,
  // which YAML 1.1 readers disagree on). Quoted scalars are strings.
  bool field(const std::string& key, double& out, Presence p = optional);
  bool field(const std::string& key, int& out, Presence p = optional);
  bool field(const std::string& key, std::int64_t& out, Presence p = optional);
  bool field(const std::string& key, bool& out, Presence p = optional);
  bool field(const std::string& key, std::string& out, Presence p = optional);
  bool field(const std::string& key, std::vector<double>& out, Presence p = optional);
  bool field(const std::string& key, std::vector<int>& out, Presence p = optional);
  bool field(const std::string& key, std::vector<std::int64_t>& out, Presence p = optional);
  bool field(const std::string& key, std::vector<std::string>& out, Presence p = optional);

  // A sequence of exactly N numbers, e.g. a lever arm [x, y, z].
  template <std::size_t N>
  bool field(const std::string& key, std::array<double, N>& out, Presence p = optional) {
    return fixed_numbers(key, out.data(), N, p);
  }

  template <class E>
  requires std::is_enum_v<E>
  bool field(const std::string& key, E& out, const std::type_identity_t<Choices<E>>& choices,
             Presence p = optional) {
    std::vector<std::string> names;
    for (const auto& choice : choices) names.push_back(choice.first);
    std::size_t index = 0;
    if (!choice(key, names, index, p)) return false;
    out = choices[index].second;
    return true;
  }

  // A nested mapping. An absent optional section is bound as an empty mapping (so its
  // own required keys are still enforced); `key:` with no value is an empty mapping.
  bool section(const std::string& key, const std::function<void(MapBinder&)>& bind,
               Presence p = optional);

  // A sequence of mappings, one T per element, each starting from T{} (its defaults).
  // A present sequence replaces the previous contents of `out`.
  template <class T, class F>
  bool sequence(const std::string& key, std::vector<T>& out, F&& bind, Presence p = optional) {
    std::vector<T> items;
    const bool ok = mappings(
        key, p, [&](std::size_t n) { items.resize(n); },
        [&](MapBinder& m, std::size_t i) { bind(m, items[i]); });
    if (ok) out = std::move(items);
    return ok;
  }

 private:
  friend class Binder;
  struct Entry {
    std::string key;
    YAML::Node key_node;
    YAML::Node value;
    bool consumed = false;
  };

  MapBinder(BindContext& ctx, const YAML::Node& node, std::string path, const YAML::Mark& anchor);
  const Entry* find(const std::string& key) const;
  Entry* find(const std::string& key);
  Entry* take(const std::string& key, Presence p);
  std::string child(const std::string& key) const;
  bool scalar(const std::string& key, Presence p,
              const std::function<bool(const YAML::Node&, std::string&)>& convert);
  bool list(const std::string& key, Presence p, const std::function<void(std::size_t)>& resize,
            const std::function<bool(const YAML::Node&, std::size_t, std::string&)>& convert);
  bool fixed_numbers(const std::string& key, double* out, std::size_t n, Presence p);
  bool choice(const std::string& key, const std::vector<std::string>& names, std::size_t& index,
              Presence p);
  bool mappings(const std::string& key, Presence p, const std::function<void(std::size_t)>& resize,
                const std::function<void(MapBinder&, std::size_t)>& bind);
  void bind_child(const YAML::Node& node, const std::string& path, const YAML::Mark& anchor,
                  const std::function<void(MapBinder&)>& bind);
  void finish();  // reports the keys no call consumed

  BindContext& ctx_;
  std::string path_;
  YAML::Mark anchor_;  // where "missing key" and absent-default problems point
  std::vector<Entry> entries_;
  std::vector<std::string> known_;  // keys the bindings asked for: the suggestions
};

// Binds one document. Typical use: root() once, then check() with the core
// validate() of the filled struct, then Diagnostics::throw_if_any().
class Binder {
 public:
  Binder(const YamlDocument& doc, Diagnostics& diagnostics);
  ~Binder();
  Binder(const Binder&) = delete;
  Binder& operator=(const Binder&) = delete;

  // Binds the top-level mapping; unknown top-level keys are reported when `bind` returns.
  void root(const std::function<void(MapBinder&)>& bind);
  // Reports core range issues at the mark of their key, or, for an absent key, at the
  // nearest enclosing mapping that is present.
  void check(const std::vector<ConfigIssue>& issues);
  // Key paths that the bindings asked for but the document lacks (defaults in effect).
  const std::vector<std::string>& absent_keys() const;

 private:
  const YamlDocument& doc_;
  std::unique_ptr<BindContext> ctx_;
};

// Runs `body`; any exception other than ConfigError (yaml-cpp's included) becomes a
// ConfigError naming `file`, so that callers have exactly one exception to handle.
void guarded(const std::string& file, const std::function<void()>& body);

// The whole pipeline for one document: bind onto Cfg{}, validate, throw ConfigError
// with every problem. `bind(MapBinder& root, Cfg&)`, `validate(const Cfg&)` returns
// std::vector<ConfigIssue>.
template <class Cfg, class Bind, class Validate>
Cfg bind_document(const YamlDocument& doc, Bind&& bind, Validate&& validate) {
  Cfg cfg{};
  guarded(doc.name(), [&] {
    Diagnostics diagnostics;
    Binder binder(doc, diagnostics);
    binder.root([&](MapBinder& root) { bind(root, cfg); });
    binder.check(validate(static_cast<const Cfg&>(cfg)));
    diagnostics.throw_if_any();
  });
  return cfg;
}

}  // namespace ftimu::io
