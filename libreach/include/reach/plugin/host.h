// SPDX-License-Identifier: Apache-2.0
// For programs that load plugins (the reach command, the bindings): find plugin libraries,
// dlopen them, check their ABI version and merge their types into a registry.
//
// A spec's "plugin": "NAME" is found as reach-plugin-NAME.so in, in this order:
//   1. each directory of the environment variable REACH_PLUGIN_PATH (separated by ':');
//   2. <libdir>/reach/plugins, next to the libreach that is running (the installed plugins);
//   3. the build tree's plugin directory (so `reach` works from a build without installing),
//      only for a libreach that runs from that build tree (an installed one never looks there).
// A file is read before it is loaded: one that is not a 64-bit ELF shared library for this
// machine, or is truncated (a segment or header table beyond its end), is refused.
// Every failure is a PluginError saying which file and why: a missing file, a library without
// the entry point, another ABI version, a type registered twice, an exception thrown while
// registering. A refused plugin adds nothing to the registry. Loaded libraries stay loaded
// for the life of the process (their factories live in the registry).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "reach/plugin/registry.h"

namespace reach {

class PluginLoader {
 public:
  explicit PluginLoader(Registry& registry,
                        std::vector<std::filesystem::path> search_path = default_search_path());

  static std::vector<std::filesystem::path> default_search_path();
  /// The file name plugin `name` is looked up as: "reach-plugin-NAME.so".
  static std::string file_name(const std::string& name);
  /// A plugin name is 1 to 64 of [A-Za-z0-9_-], starting with a letter or digit (no '/', no
  /// ".."): anything else is a PluginError, before any path is formed.
  static void check_name(const std::string& name);

  /// Loads the plugin library at `path` (the CLI's --plugin) and returns what it registered.
  const PluginInfo& load_file(const std::filesystem::path& path);
  /// Makes plugin `name` available: registered already, or loaded from the search path.
  const PluginInfo& require(const std::string& name);
  /// Every plugin library on the search path (first occurrence of each name).
  std::vector<std::filesystem::path> available() const;

  const std::vector<std::filesystem::path>& search_path() const { return search_path_; }
  Registry& registry() { return registry_; }

 private:
  Registry& registry_;
  std::vector<std::filesystem::path> search_path_;
};

}  // namespace reach
