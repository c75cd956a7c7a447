// The YAML binding of every section, from the rows of the config structs
// (core/setting.hpp): each row's key is bound onto its field, so a key no row
// declares is an unknown key, and a new row is bound without an edit here.
#include "ftimu/io/formats/config_loader.hpp"

#include <type_traits>

namespace ftimu::io {
namespace {

struct BindVisitor {
  MapBinder& m;

  template <class T>
  void leaf(const SettingInfo& info, T& value) {
    const Presence p = info.required() ? MapBinder::required : MapBinder::optional;
    if constexpr (std::is_enum_v<T>) {
      Choices<T> choices;
      for (const SettingChoice<T>& c : setting_choices(T{}))
        choices.emplace_back(std::string(c.name), c.value);
      m.field(std::string(info.key), value, choices, p);
    } else {
      m.field(std::string(info.key), value, p);
    }
  }
  template <class F, class P>
  void section(const SettingInfo& info, F&& visit, P& part) {
    m.section(std::string(info.key), [&](MapBinder& s) { visit(BindVisitor{s}, part); });
  }
  template <class T>
  void list(const SettingInfo& info, std::vector<T>& items) {
    m.sequence(std::string(info.key), items,
               [](MapBinder& s, T& item) { visit_settings(BindVisitor{s}, item); });
  }
};

}  // namespace

void bind(MapBinder& root, Config& c) {
  visit_settings(BindVisitor{root}, c);
}

Config load_config(const YamlDocument& doc, DeviceRequirement devices) {
  return bind_document<Config>(
      doc, [](MapBinder& root, Config& c) { bind(root, c); },
      [devices](const Config& c) { return validate(c, devices); });
}

Config load_config(const std::string& path, DeviceRequirement devices) {
  return load_config(YamlDocument::from_file(path), devices);
}

Config load_config_text(const std::string& text, const std::string& name,
                        DeviceRequirement devices) {
  return load_config(YamlDocument::from_string(text, name), devices);
}

}  // namespace ftimu::io
