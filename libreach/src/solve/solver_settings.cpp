// SPDX-License-Identifier: Apache-2.0
#include "reach/solve/solver_settings.h"

#include <algorithm>
#include <iterator>
#include <sstream>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "reach/json/json_node.h"
#include "reach/json/parameter.h"

namespace reach {

std::optional<StoredValues> parse_stored_values(std::string_view name, bool* deprecated) {
  if (deprecated) *deprecated = false;
  for (const auto& [n, v] : kStoredValuesNames)
    if (n == name) return v;
  for (const auto& [n, v] : kStoredValuesAliases)
    if (n == name) {
      if (deprecated) *deprecated = true;
      return v;
    }
  return std::nullopt;
}

std::string_view to_string(BoundsAbstraction a) {
  for (const auto& [n, value] : kBoundsAbstractionNames)
    if (value == a) return n;
  return "?";
}

std::string_view to_string(StoredValues v) {
  for (const auto& [n, value] : kStoredValuesNames)
    if (value == v) return n;
  return "?";
}

namespace {

template <class T>
nlohmann::json to_json_value(const T& value) {
  if constexpr (std::is_enum_v<T>)
    return std::string(to_string(value));
  else
    return value;
}

// "\"a\", \"b\" or \"c\"" for an enum's names.
template <class T>
std::string quoted_names() {
  std::string out;
  const auto& names = enum_names(T{});
  const std::size_t n = std::size(names);
  for (std::size_t i = 0; i < n; ++i)
    out += (i == 0 ? "" : (i + 1 == n ? " or " : ", ")) + std::string("\"") +
           std::string(names[i].first) + "\"";
  return out;
}

// A setting's value from JSON: the same rules as the parameter table (types and ranges), for
// the nlohmann path (from_json), where no spec node checked it first.
template <class T>
void from_json_value(const nlohmann::json& j, const char* name, const SettingRange* range, T& out) {
  auto fail = [&](const std::string& expected) {
    throw nlohmann::json::other_error::create(
        501, std::string("solver setting '") + name + "': expected " + expected, &j);
  };
  if constexpr (std::is_same_v<T, StoredValues>) {
    const auto v = j.is_string() ? parse_stored_values(j.get<std::string>()) : std::nullopt;
    if (!v) fail(quoted_names<T>());
    out = *v;
  } else if constexpr (std::is_enum_v<T>) {
    bool found = false;
    for (const auto& [n, v] : enum_names(T{}))
      if (j.is_string() && j.get<std::string>() == n) out = v, found = true;
    if (!found) fail(quoted_names<T>());
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!j.is_boolean()) fail("a boolean");
    out = j.get<bool>();
  } else {
    if constexpr (std::is_integral_v<T>) {
      if (!j.is_number_integer()) fail("an integer");
    } else if (!j.is_number()) {
      fail("a number");
    }
    const double x = j.get<double>();
    if (range && (x < range->minimum || x > range->maximum)) {
      std::ostringstream bounds;
      bounds << "a value in [" << range->minimum << ", " << range->maximum << "]";
      fail(bounds.str());
    }
    out = j.get<T>();
  }
}

}  // namespace

std::vector<Parameter> settings_parameters(SettingPlace place,
                                           std::vector<std::string_view> names) {
  std::vector<Parameter> out;
  SolverSettings defaults;
  defaults.visit([&](SettingPlace at, const char* name, auto& member, const char* doc,
                     const SettingRange* range) {
    if (at != place) return;
    if (!names.empty() && std::find(names.begin(), names.end(), name) == names.end()) return;
    using T = std::decay_t<decltype(member)>;
    Parameter p{.name = name, .doc = doc, .default_value = to_json_value(member)};
    if constexpr (std::is_enum_v<T>) {
      p.type = ParamType::String;
      for (const auto& [n, v] : enum_names(T{}))
        p.choices.emplace_back(n);
    } else if constexpr (std::is_same_v<T, bool>) {
      p.type = ParamType::Boolean;
    } else {
      p.type = std::is_integral_v<T> ? ParamType::Integer : ParamType::Number;
    }
    if (range) {
      p.minimum = range->minimum;
      p.maximum = range->maximum;
    }
    out.push_back(std::move(p));
  });
  return out;
}

void read_settings(const JsonNode& node, SettingPlace place, SolverSettings& s) {
  s.visit(
      [&](SettingPlace at, const char* name, auto& member, const char*, const SettingRange* range) {
        if (at != place) return;
        const auto v = node.find(name);
        if (!v) return;
        using T = std::decay_t<decltype(member)>;
        if constexpr (std::is_enum_v<T>)
          member = v->as_enum(enum_names(T{}));
        else if constexpr (std::is_same_v<T, bool>)
          member = v->as_bool();
        else if constexpr (std::is_integral_v<T>)
          member = static_cast<T>(v->as_integer(static_cast<Index>(range->minimum),
                                                static_cast<Index>(range->maximum)));
        else
          member = v->as_real();
      });
}

void to_json(nlohmann::json& j, const SolverSettings& s) {
  j = nlohmann::json::object();
  SolverSettings copy = s;
  copy.visit([&](SettingPlace, const char* name, auto& member, const char*, const SettingRange*) {
    j[name] = to_json_value(member);
  });
}

void from_json(const nlohmann::json& j, SolverSettings& s) {
  std::string known;
  s.visit([&](SettingPlace, const char* name, auto&, const char*, const SettingRange*) {
    known += (known.empty() ? "" : ", ") + std::string(name);
  });
  for (const auto& [key, value] : j.items()) {
    bool found = false;
    s.visit([&, &key = key, &value = value](SettingPlace, const char* name, auto& member,
                                            const char*, const SettingRange* range) {
      if (key != name) return;
      found = true;
      from_json_value(value, name, range, member);
    });
    if (!found)
      throw nlohmann::json::other_error::create(
          501, "unknown solver setting '" + key + "' (known: " + known + ")", &j);
  }
}

}  // namespace reach
