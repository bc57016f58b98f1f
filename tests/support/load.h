// Loading specs in tests: the built-in types plus the surveillance plugin, registered by direct
// call (the reach command loads the plugin from its module instead; tests/plugin checks that).
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "reach/builtin/builtin_types.h"
#include "reach/pipeline.h"
#include "reach/surveillance/plugin.h"

namespace reach::test {

inline Registry& registry() {
  static Registry r = [] {
    Registry reg = builtin_registry();
    surveillance::register_plugin(reg);
    return reg;
  }();
  return r;
}

inline LoadedProblem load_file(const std::filesystem::path& path, const BuildOptions& o = {}) {
  return load_problem(path, registry(), nullptr, o);
}

inline LoadedProblem load_json(const nlohmann::json& j, const std::string& name,
                               const BuildOptions& o = {}) {
  return load_problem(JsonDocument::parse(j.dump(), name), registry(), nullptr, o);
}

inline std::filesystem::path source_path(const std::string& relative) {
  return std::filesystem::path(REACH_SOURCE_DIR) / relative;
}

}  // namespace reach::test
