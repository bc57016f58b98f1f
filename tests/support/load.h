// SPDX-License-Identifier: Apache-2.0
// Loading specs in the core tests as the reach command does: the built-in types, and the plugins
// a spec names loaded at run time from the build tree (REACH_TEST_BUILD_PLUGIN_DIR). The core test
// binary links no plugin. A core-only build (REACH_BUILD_SURVEILLANCE=OFF) has no surveillance
// plugin: has_plugin() tells, and the loops over shipped specs skip those that name a plugin that
// was not built, saying how many (the plugin's own tests are in its own binary). The
// surveillance plugin's test binary links the plugin and defines REACH_TEST_LINKS_SURVEILLANCE:
// its registry has the plugin registered by direct call (its tests use the plugin's C++ types).
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "reach/builtin/builtin_types.h"
#include "reach/pipeline.h"
#include "reach/plugin/host.h"
#ifdef REACH_TEST_LINKS_SURVEILLANCE
#include "reach/surveillance/plugin.h"
#endif

namespace reach::test {

inline Registry& registry() {
  static Registry r = [] {
    Registry reg = builtin_registry();
#ifdef REACH_TEST_LINKS_SURVEILLANCE
    surveillance::register_plugin(reg);
#endif
    return reg;
  }();
  return r;
}

inline PluginLoader& loader() {
  static PluginLoader l(registry(), {REACH_TEST_BUILD_PLUGIN_DIR});
  return l;
}

/// True if plugin `name` was built (and can be loaded by the specs that name it).
inline bool has_plugin(const std::string& name) {
  return std::filesystem::exists(std::filesystem::path(REACH_TEST_BUILD_PLUGIN_DIR) /
                                 PluginLoader::file_name(name));
}

/// Loads plugin `name` into registry() (for tests of the registry as a whole); false if it was
/// not built.
inline bool require_plugin(const std::string& name) {
  if (!has_plugin(name)) return false;
  loader().require(name);
  return true;
}

/// Loads every plugin the build tree has, so that the registry is the same whatever the order
/// of the specs a test reads (a plugin's types are known once any spec has named it).
inline void load_built_plugins() {
  for (const auto& path : loader().available()) {
    const std::string stem = path.stem().string().substr(std::string("reach-plugin-").size());
    if (registry().plugin(stem) == nullptr) loader().require(stem);
  }
}

/// The plugin a spec's text names that was not built, or "" (the spec can be loaded). A fixture
/// whose file name starts with "surveillance_" is about the in-tree surveillance plugin even if
/// it does not name it (a spec that forgets to).
inline std::string missing_plugin(const std::string& text, const std::string& file_name = "") {
  if (file_name.rfind("surveillance_", 0) == 0 && !has_plugin("surveillance"))
    return "surveillance";
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (!j.is_object() || !j.contains("plugin")) return {};
  const auto names = j["plugin"].is_array() ? j["plugin"] : nlohmann::json::array({j["plugin"]});
  for (const auto& n : names)
    if (n.is_string() && !has_plugin(n.get<std::string>())) return n.get<std::string>();
  return {};
}

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline LoadedProblem load_file(const std::filesystem::path& path, const BuildOptions& o = {}) {
  return load_problem(path, registry(), &loader(), o);
}

inline LoadedProblem load_json(const nlohmann::json& j, const std::string& name,
                               const BuildOptions& o = {}) {
  return load_problem(JsonDocument::parse(j.dump(), name), registry(), &loader(), o);
}

inline std::filesystem::path source_path(const std::string& relative) {
  return std::filesystem::path(REACH_SOURCE_DIR) / relative;
}

}  // namespace reach::test
