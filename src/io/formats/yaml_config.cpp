#include "ftimu/io/formats/yaml_config.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

#include <yaml-cpp/eventhandler.h>  // not in yaml.h

namespace ftimu::io {

// State shared by every MapBinder of one Binder.
struct BindContext {
  std::string file;
  Diagnostics& diagnostics;
  std::map<std::string, YAML::Mark> located;  // present key path → where it is
  std::vector<std::string> absent;

  void error(const YAML::Mark& mark, const std::string& path, const std::string& message) {
    // yaml-cpp marks are 0-based, and -1 for nodes that have no place (empty document).
    diagnostics.add(
        {file, std::max(mark.line, 0) + 1, std::max(mark.column, 0) + 1, path, message});
  }
};

namespace {

// ---- Scalars under the YAML 1.2 core schema, applied to plain scalars only -----------------
// yaml-cpp tags a plain scalar "?" and a quoted one "!": `"0.5"` is a string, as YAML says.

bool is_plain(const YAML::Node& n) {
  return n.IsScalar() && n.Tag() == "?";
}

bool parse_bool(const std::string& s, bool& out) {
  const bool is_true = s == "true" || s == "True" || s == "TRUE";
  if (!is_true && s != "false" && s != "False" && s != "FALSE") return false;
  out = is_true;
  return true;
}

bool all_of(std::string_view s, const char* set) {
  return !s.empty() && s.find_first_not_of(set) == std::string_view::npos;
}

// Whole numbers: [-+]?[0-9]+ | 0x[0-9a-fA-F]+ | 0o[0-7]+. `overflow` tells a well-formed
// integer that does not fit from a string that is no integer at all.
bool parse_int(const std::string& s, std::int64_t& out, bool& overflow) {
  overflow = false;
  std::string_view v = s;
  int base = 10;
  if (v.starts_with("0x") || v.starts_with("0o")) {
    base = v[1] == 'x' ? 16 : 8;
    v.remove_prefix(2);
    if (!all_of(v, base == 16 ? "0123456789abcdefABCDEF" : "01234567")) return false;
  } else {
    std::string_view digits = v;
    if (!digits.empty() && (digits[0] == '+' || digits[0] == '-')) digits.remove_prefix(1);
    if (!all_of(digits, "0123456789")) return false;
    if (v[0] == '+') v.remove_prefix(1);  // from_chars takes '-' but not '+'
  }
  const auto r = std::from_chars(v.data(), v.data() + v.size(), out, base);
  overflow = r.ec == std::errc::result_out_of_range;
  return r.ec == std::errc() && r.ptr == v.data() + v.size();
}

// [-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)? plus .inf/-.inf/.nan. Checked by
// hand first because from_chars would also take "inf", "nan" and hex floats.
bool is_float_syntax(std::string_view v) {
  if (!v.empty() && (v[0] == '+' || v[0] == '-')) v.remove_prefix(1);
  const auto digits = [&v] {
    std::size_t n = 0;
    while (n < v.size() && v[n] >= '0' && v[n] <= '9') ++n;
    v.remove_prefix(n);
    return n;
  };
  std::size_t mantissa = digits();
  if (!v.empty() && v[0] == '.') {
    v.remove_prefix(1);
    mantissa += digits();
  }
  if (mantissa == 0) return false;
  if (!v.empty() && (v[0] == 'e' || v[0] == 'E')) {
    v.remove_prefix(1);
    if (!v.empty() && (v[0] == '+' || v[0] == '-')) v.remove_prefix(1);
    if (digits() == 0) return false;
  }
  return v.empty();
}

enum class Parsed { ok, not_a_number, out_of_range };

Parsed parse_double(const std::string& s, double& out) {
  std::string_view v = s;
  const bool negative = !v.empty() && v[0] == '-';
  if (!v.empty() && (v[0] == '+' || v[0] == '-')) v.remove_prefix(1);
  if (v == ".inf" || v == ".Inf" || v == ".INF") {
    out = negative ? -std::numeric_limits<double>::infinity()
                   : std::numeric_limits<double>::infinity();
    return Parsed::ok;
  }
  if (s == ".nan" || s == ".NaN" || s == ".NAN") {
    out = std::numeric_limits<double>::quiet_NaN();
    return Parsed::ok;
  }
  if (!is_float_syntax(s)) return Parsed::not_a_number;
  const char* first = s.data() + (s[0] == '+' ? 1 : 0);  // from_chars rejects '+'
  const auto r = std::from_chars(first, s.data() + s.size(), out);
  if (r.ec == std::errc::result_out_of_range) return Parsed::out_of_range;
  return r.ec == std::errc() ? Parsed::ok : Parsed::not_a_number;
}

std::string quoted(const std::string& s) {
  constexpr std::size_t kMax = 40;  // a pasted paragraph should not flood the terminal
  return "\"" + (s.size() > kMax ? s.substr(0, kMax) + "..." : s) + "\"";
}

// What a node is, for "expected X, got <this>".
std::string describe(const YAML::Node& n) {
  if (n.IsNull()) return "null";
  if (n.IsMap()) return "mapping";
  if (n.IsSequence()) return "sequence";
  if (!n.IsScalar()) return "nothing";
  const std::string& s = n.Scalar();
  if (!is_plain(n)) return "string " + quoted(s);
  bool b = false;
  std::int64_t i = 0;
  double d = 0.0;
  bool overflow = false;
  if (parse_bool(s, b)) return "bool " + s;
  if (parse_int(s, i, overflow) || overflow) return "integer " + s;
  if (parse_double(s, d) != Parsed::not_a_number) return "number " + s;
  return "string " + quoted(s);
}

bool fail(std::string& error, std::string message) {
  error = std::move(message);
  return false;
}

bool to_double(const YAML::Node& n, double& out, std::string& error) {
  if (is_plain(n)) {
    const Parsed p = parse_double(n.Scalar(), out);
    if (p == Parsed::ok) return true;
    if (p == Parsed::out_of_range) return fail(error, "number " + n.Scalar() + " is out of range");
  }
  error = "expected number, got " + describe(n);
  return false;
}

bool to_int64(const YAML::Node& n, std::int64_t& out, std::string& error) {
  bool overflow = false;
  if (is_plain(n)) {
    if (parse_int(n.Scalar(), out, overflow)) return true;
    if (overflow) return fail(error, "integer " + n.Scalar() + " does not fit in 64 bits");
  }
  error = "expected integer, got " + describe(n);
  return false;
}

bool to_int(const YAML::Node& n, int& out, std::string& error) {
  std::int64_t wide = 0;
  if (!to_int64(n, wide, error)) return false;
  if (wide < std::numeric_limits<int>::min() || wide > std::numeric_limits<int>::max()) {
    error = "integer " + n.Scalar() + " is out of range [" +
            std::to_string(std::numeric_limits<int>::min()) + ", " +
            std::to_string(std::numeric_limits<int>::max()) + "]";
    return false;
  }
  out = static_cast<int>(wide);
  return true;
}

bool to_bool(const YAML::Node& n, bool& out, std::string& error) {
  if (is_plain(n) && parse_bool(n.Scalar(), out)) return true;
  error = "expected bool (true or false), got " + describe(n);
  return false;
}

// Any scalar is a string (a path "123" is fine); null and collections are not.
bool to_string(const YAML::Node& n, std::string& out, std::string& error) {
  if (!n.IsScalar()) return fail(error, "expected string, got " + describe(n));
  out = n.Scalar();
  return true;
}

// ---- "did you mean" ------------------------------------------------------------------------

// Optimal string alignment distance (Levenshtein plus adjacent transposition: "alpah"
// is one edit from "alpha"), case-insensitive.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  const auto lower = [](char c) {
    return static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  };
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) &&
          lower(a[i - 2]) == lower(b[j - 1]))
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

// The closest candidate if it is close enough to be a plausible typo, else "".
std::string closest(const std::string& word, const std::vector<std::string>& candidates) {
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  std::string best;
  std::size_t best_distance = limit + 1;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    // Also keep at least half of the letters: "c" is one edit from "a", but no typo of it.
    if (d < best_distance && 2 * d <= std::max(word.size(), c.size())) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

std::string join(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) {
    if (!out.empty()) out += ", ";
    out += w;
  }
  return out;
}

std::string parent_path(const std::string& path) {
  const std::size_t cut = path.find_last_of(".[");
  return cut == std::string::npos ? std::string() : path.substr(0, cut);
}

// A null value (`key:`) has the mark of whatever follows it, often the next line:
// point at the key instead.
YAML::Mark value_mark(const YAML::Node& key, const YAML::Node& value) {
  return value.IsNull() ? key.Mark() : value.Mark();
}

}  // namespace

// ---- Diagnostics and ConfigError -----------------------------------------------------------

std::string ConfigDiagnostic::to_string() const {
  std::ostringstream out;
  out << file << ':';
  if (line > 0) out << line << ':' << col << ':';
  if (!key_path.empty()) out << ' ' << key_path << ':';
  out << ' ' << message;
  return out.str();
}

namespace {
std::string render(const std::vector<ConfigDiagnostic>& diagnostics) {
  std::string text;
  for (const auto& d : diagnostics) {
    if (!text.empty()) text += '\n';
    text += d.to_string();
  }
  return text;
}
}  // namespace

ConfigError::ConfigError(std::vector<ConfigDiagnostic> diagnostics)
    : std::runtime_error(render(diagnostics)), diagnostics_(std::move(diagnostics)) {}

void Diagnostics::throw_if_any() const {
  if (list_.empty()) return;
  std::vector<ConfigDiagnostic> sorted = list_;
  // File order reads like a compiler's output; stable keeps same-place messages in order.
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
    return std::tie(a.file, a.line, a.col) < std::tie(b.file, b.line, b.col);
  });
  throw ConfigError(std::move(sorted));
}

void guarded(const std::string& file, const std::function<void()>& body) {
  try {
    body();
  } catch (const ConfigError&) {
    throw;
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() ? 0 : e.mark.line + 1;
    throw ConfigError({{file, line, line > 0 ? e.mark.column + 1 : 0, "", e.msg}});
  } catch (const std::exception& e) {
    throw ConfigError({{file, 0, 0, "", std::string("internal error: ") + e.what()}});
  }
}

// ---- YamlDocument --------------------------------------------------------------------------

namespace {

// Where each document's root node begins, from the parser's events.
class DocumentMarks : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> roots;

  void OnDocumentStart(const YAML::Mark&) override { fresh_ = true; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { node(m); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { node(m); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                const std::string&) override {
    node(m);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    node(m);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    node(m);
  }
  void OnMapEnd() override {}

 private:
  void node(const YAML::Mark& m) {
    if (fresh_) roots.push_back(m);
    fresh_ = false;
  }
  bool fresh_ = false;
};

bool same_place(const YAML::Mark& a, const YAML::Mark& b) {
  return a.pos == b.pos && a.line == b.line && a.column == b.column;
}

}  // namespace

YamlDocument YamlDocument::from_string(const std::string& text, const std::string& name) {
  // Not YAML::LoadAll: in yaml-cpp 0.7 (Debian 12) it loops forever, allocating
  // until the OOM killer comes, on some invalid input such as "  a:\n ,\n" (found by
  // fuzz_config): the parser then reports an endless run of empty documents that
  // consume nothing (jbeder/yaml-cpp#1040, fixed upstream by #1319). So the
  // documents are counted with a parser loop we can stop, and the first is loaded.
  DocumentMarks marks;
  YAML::Node root;
  guarded(name, [&] {
    std::istringstream in(text);
    YAML::Parser parser(in);
    while (parser.HandleNextDocument(marks)) {
      const auto n = marks.roots.size();
      if (n >= 2 && same_place(marks.roots[n - 1], marks.roots[n - 2])) {
        const YAML::Mark m = marks.roots[n - 1];
        throw ConfigError({{name, std::max(m.line, 0) + 1, std::max(m.column, 0) + 1, "",
                            "not valid YAML: cannot parse from here"}});
      }
    }
    if (marks.roots.size() <= 1) root = YAML::Load(text);
  });
  if (marks.roots.size() > 1) {
    // yaml-cpp's Load() would silently drop everything after the first `---`.
    const YAML::Mark m = marks.roots[1];
    throw ConfigError(
        {{name, std::max(m.line, 0) + 1, std::max(m.column, 0) + 1, "",
          "expected one YAML document, found " + std::to_string(marks.roots.size())}});
  }
  return YamlDocument(name, root);
}

YamlDocument YamlDocument::from_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ConfigError({{path, 0, 0, "", "cannot read: is a directory"}});
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ConfigError({{path, 0, 0, "", std::string("cannot open: ") + std::strerror(errno)}});
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError({{path, 0, 0, "", "cannot read: I/O error"}});
  return from_string(text.str(), path);
}

// ---- MapBinder -----------------------------------------------------------------------------

MapBinder::MapBinder(BindContext& ctx, const YAML::Node& node, std::string path,
                     const YAML::Mark& anchor)
    : ctx_(ctx), path_(std::move(path)), anchor_(anchor) {
  if (!node.IsMap()) return;  // null: an empty mapping
  // yaml-cpp 0.7 keeps duplicate keys as separate pairs, and node[key] returns the
  // first: catch them here, where both are still visible.
  for (const auto& pair : node) {
    // By value: yaml-cpp's iterator hands out proxies, a reference into one dangles.
    const YAML::Node k = pair.first;
    if (!k.IsScalar()) {
      ctx_.error(k.Mark(), path_, "a key must be a string, got " + describe(k));
      continue;
    }
    if (const Entry* first = find(k.Scalar())) {
      const YAML::Mark m = first->key_node.Mark();
      ctx_.error(k.Mark(), child(k.Scalar()),
                 "duplicate key (first at line " + std::to_string(m.line + 1) + ":" +
                     std::to_string(m.column + 1) + ")");
      continue;
    }
    entries_.push_back({k.Scalar(), k, pair.second, false});
  }
}

const MapBinder::Entry* MapBinder::find(const std::string& key) const {
  for (const auto& e : entries_)
    if (e.key == key) return &e;
  return nullptr;
}

MapBinder::Entry* MapBinder::find(const std::string& key) {
  for (auto& e : entries_)
    if (e.key == key) return &e;
  return nullptr;
}

std::string MapBinder::child(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

MapBinder::Entry* MapBinder::take(const std::string& key, Presence p) {
  known_.push_back(key);
  Entry* e = find(key);
  if (e == nullptr) {
    if (p == Presence::required)
      ctx_.error(anchor_, child(key), "missing required key");
    else
      ctx_.absent.push_back(child(key));
    return nullptr;
  }
  e->consumed = true;
  ctx_.located[child(key)] = value_mark(e->key_node, e->value);
  return e;
}

bool MapBinder::scalar(const std::string& key, Presence p,
                       const std::function<bool(const YAML::Node&, std::string&)>& convert) {
  const Entry* e = take(key, p);
  if (e == nullptr) return false;
  std::string error;
  if (convert(e->value, error)) return true;
  ctx_.error(value_mark(e->key_node, e->value), child(key), error);
  return false;
}

// Adapts a converter so that `out` is written only when the whole conversion succeeds.
template <class T, class Convert>
std::function<bool(const YAML::Node&, std::string&)> into(T& out, Convert convert) {
  return [&out, convert](const YAML::Node& n, std::string& error) {
    T v{};
    if (!convert(n, v, error)) return false;
    out = std::move(v);
    return true;
  };
}

bool MapBinder::field(const std::string& key, double& out, Presence p) {
  return scalar(key, p, into(out, to_double));
}
bool MapBinder::field(const std::string& key, int& out, Presence p) {
  return scalar(key, p, into(out, to_int));
}
bool MapBinder::field(const std::string& key, std::int64_t& out, Presence p) {
  return scalar(key, p, into(out, to_int64));
}
bool MapBinder::field(const std::string& key, bool& out, Presence p) {
  return scalar(key, p, into(out, to_bool));
}
bool MapBinder::field(const std::string& key, std::string& out, Presence p) {
  return scalar(key, p, into(out, to_string));
}

bool MapBinder::list(
    const std::string& key, Presence p, const std::function<void(std::size_t)>& resize,
    const std::function<bool(const YAML::Node&, std::size_t, std::string&)>& convert) {
  const Entry* e = take(key, p);
  if (e == nullptr) return false;
  if (!e->value.IsSequence()) {
    ctx_.error(value_mark(e->key_node, e->value), child(key),
               "expected sequence, got " + describe(e->value));
    return false;
  }
  resize(e->value.size());
  bool ok = true;
  std::size_t i = 0;
  for (const auto& item : e->value) {
    std::string error;
    if (!convert(item, i, error)) {
      ctx_.error(item.IsNull() ? e->key_node.Mark() : item.Mark(),
                 child(key) + "[" + std::to_string(i) + "]", error);
      ok = false;
    }
    ++i;
  }
  return ok;
}

// All or nothing, like the scalar fields: one bad element leaves `out` as it was.
#define FTIMU_BIND_LIST(T, convert)                                                \
  bool MapBinder::field(const std::string& key, std::vector<T>& out, Presence p) { \
    std::vector<T> items;                                                          \
    const bool ok = list(                                                          \
        key, p, [&](std::size_t n) { items.resize(n); },                           \
        [&](const YAML::Node& n, std::size_t i, std::string& e) {                  \
          return convert(n, items[i], e);                                          \
        });                                                                        \
    if (ok) out = std::move(items);                                                \
    return ok;                                                                     \
  }
FTIMU_BIND_LIST(double, to_double)
FTIMU_BIND_LIST(int, to_int)
FTIMU_BIND_LIST(std::int64_t, to_int64)
FTIMU_BIND_LIST(std::string, to_string)
#undef FTIMU_BIND_LIST

bool MapBinder::fixed_numbers(const std::string& key, double* out, std::size_t n, Presence p) {
  std::vector<double> values;
  if (!field(key, values, p)) return false;  // absent, not a sequence, or a bad element
  if (values.size() != n) {
    ctx_.error(ctx_.located[child(key)], child(key),
               "expected sequence of " + std::to_string(n) + " numbers, got " +
                   std::to_string(values.size()));
    return false;
  }
  std::copy(values.begin(), values.end(), out);
  return true;
}

bool MapBinder::choice(const std::string& key, const std::vector<std::string>& names,
                       std::size_t& index, Presence p) {
  return scalar(key, p, [&](const YAML::Node& n, std::string& error) {
    if (n.IsScalar()) {
      const auto it = std::find(names.begin(), names.end(), n.Scalar());
      if (it != names.end()) {
        index = static_cast<std::size_t>(it - names.begin());
        return true;
      }
    }
    error = "expected one of " + join(names) + "; got " + describe(n);
    const std::string guess = n.IsScalar() ? closest(n.Scalar(), names) : "";
    if (!guess.empty()) error += " (did you mean '" + guess + "'?)";
    return false;
  });
}

void MapBinder::bind_child(const YAML::Node& node, const std::string& path,
                           const YAML::Mark& anchor, const std::function<void(MapBinder&)>& bind) {
  MapBinder sub(ctx_, node, path, anchor);
  bind(sub);
  sub.finish();
}

bool MapBinder::section(const std::string& key, const std::function<void(MapBinder&)>& bind,
                        Presence p) {
  const Entry* e = take(key, p);
  if (e == nullptr) {
    // Bound as empty so that absent_keys() sees the whole tree and inner required keys
    // are still enforced; a missing required section was reported once, by take().
    if (p == Presence::optional) bind_child(YAML::Node(), child(key), anchor_, bind);
    return false;
  }
  if (!e->value.IsMap() && !e->value.IsNull()) {
    ctx_.error(value_mark(e->key_node, e->value), child(key),
               "expected mapping, got " + describe(e->value));
    return false;
  }
  ctx_.located[child(key)] = e->key_node.Mark();  // "filter:" reads better than its first child
  bind_child(e->value, child(key), e->key_node.Mark(), bind);
  return true;
}

bool MapBinder::mappings(const std::string& key, Presence p,
                         const std::function<void(std::size_t)>& resize,
                         const std::function<void(MapBinder&, std::size_t)>& bind) {
  const Entry* e = take(key, p);
  if (e == nullptr) return false;
  if (!e->value.IsSequence()) {
    ctx_.error(value_mark(e->key_node, e->value), child(key),
               "expected sequence, got " + describe(e->value));
    return false;
  }
  resize(e->value.size());
  const std::size_t before = ctx_.diagnostics.size();
  std::size_t i = 0;
  for (const auto& item : e->value) {
    const std::string path = child(key) + "[" + std::to_string(i) + "]";
    const YAML::Mark mark = item.IsNull() ? e->key_node.Mark() : item.Mark();
    if (item.IsMap()) {
      ctx_.located[path] = mark;
      bind_child(item, path, mark, [&](MapBinder& m) { bind(m, i); });
    } else {
      ctx_.error(mark, path, "expected mapping, got " + describe(item));
    }
    ++i;
  }
  return ctx_.diagnostics.size() == before;
}

void MapBinder::finish() {
  for (const auto& e : entries_) {
    if (e.consumed) continue;
    std::string message = "unknown key";
    const std::string guess = closest(e.key, known_);
    if (!guess.empty())
      message += " (did you mean '" + guess + "'?)";
    else if (!known_.empty() && known_.size() <= 8)
      message += " (expected one of " + join(known_) + ")";
    ctx_.error(e.key_node.Mark(), child(e.key), message);
  }
}

// ---- Binder --------------------------------------------------------------------------------

Binder::Binder(const YamlDocument& doc, Diagnostics& diagnostics)
    : doc_(doc),
      ctx_(std::make_unique<BindContext>(BindContext{doc.name(), diagnostics, {}, {}})) {}

Binder::~Binder() = default;

void Binder::root(const std::function<void(MapBinder&)>& bind) {
  const YAML::Node& root = doc_.root();
  const YAML::Mark mark = root.Mark();
  if (!root.IsMap() && !root.IsNull()) {
    ctx_->error(mark, "", "expected a mapping at the top level, got " + describe(root));
    return;
  }
  ctx_->located[""] = mark;
  MapBinder m(*ctx_, root, "", mark);
  bind(m);
  m.finish();
}

void Binder::check(const std::vector<ConfigIssue>& issues) {
  for (const auto& issue : issues) {
    std::string path = issue.key;
    auto it = ctx_->located.find(path);
    while (it == ctx_->located.end() && !path.empty()) {
      path = parent_path(path);
      it = ctx_->located.find(path);
    }
    const YAML::Mark mark = it != ctx_->located.end() ? it->second : YAML::Mark::null_mark();
    const bool exact = path == issue.key;
    ctx_->error(mark, issue.key, issue.message + (exact ? "" : " (key absent: built-in default)"));
  }
}

const std::vector<std::string>& Binder::absent_keys() const {
  return ctx_->absent;
}

}  // namespace ftimu::io
