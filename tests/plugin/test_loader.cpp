// SPDX-License-Identifier: Apache-2.0
// The plugin loader against real modules: the example plugin is loaded and solved, and every
// refusal of plugin/host.h is a PluginError with its message, leaving the registry unchanged.
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "reach/builtin/builtin_types.h"
#include "reach/core/error.h"
#include "reach/pipeline.h"
#include "reach/plugin/host.h"

namespace fs = std::filesystem;
using namespace reach;
using Catch::Matchers::Contains;

namespace {
const fs::path kModules = REACH_TEST_PLUGIN_DIR;
fs::path module(const std::string& name) {
  return kModules / PluginLoader::file_name(name);
}
}  // namespace

TEST_CASE("The example plugin loads and its noise type solves example.json", "[plugin][loader]") {
  Registry registry = builtin_registry();
  PluginLoader loader(registry, {kModules});
  auto loaded =
      load_problem(fs::path(REACH_SOURCE_DIR) / "plugins/example/example.json", registry, &loader);
  REQUIRE(registry.plugin("example") != nullptr);
  CHECK(registry.plugin("example")->path == module("example").string());
  CHECK(registry.find(TypeKind::NoiseDistribution, "triangular")->provider == "example");
  auto r = solve(loaded);
  const auto& init = loaded.built.description.initial_states;
  REQUIRE(init.size() == 2);
  // Hand calculation in example.json's description: 1.5 / 6.25 and 2.25 / 6.25.
  CHECK(std::abs(r.value(0, init[0].state) - 0.24) < 1e-12);
  CHECK(std::abs(r.value(0, init[1].state) - 0.36) < 1e-12);
  CHECK(loaded.built.description.action_labels[r.policy(0, init[0].state)] == "right");
}

TEST_CASE("A spec's plugin is found on the search path, in order", "[plugin][loader]") {
  Registry registry = builtin_registry();
  PluginLoader loader(registry, {"/nonexistent-dir", kModules});
  CHECK(loader.require("example").name == "example");
  // Loaded once: asking again returns the registered plugin.
  CHECK(&loader.require("example") == registry.plugin("example"));
  auto available = loader.available();
  CHECK(std::find(available.begin(), available.end(), module("example")) != available.end());
}

TEST_CASE("REACH_PLUGIN_PATH comes first in the default search path", "[plugin][loader]") {
  ::setenv("REACH_PLUGIN_PATH", "/first:/second", 1);
  auto path = PluginLoader::default_search_path();
  ::unsetenv("REACH_PLUGIN_PATH");
  REQUIRE(path.size() >= 3);
  CHECK(path[0] == "/first");
  CHECK(path[1] == "/second");
  CHECK(path[2].filename() == "plugins");  // <libdir>/reach/plugins
}

TEST_CASE("The loader refuses bad plugins with a clear message", "[plugin][loader][errors]") {
  Registry registry = builtin_registry();
  const auto before = registry.all().size();
  PluginLoader loader(registry, {kModules});
  SECTION("a missing plugin names the file it looked for and where") {
    CHECK_THROWS_AS(loader.require("nosuch"), PluginError);
    CHECK_THROWS_WITH(loader.require("nosuch"),
                      Contains("plugin 'nosuch' not found: no reach-plugin-nosuch.so in") &&
                          Contains(kModules.string()) && Contains("REACH_PLUGIN_PATH"));
  }
  SECTION("a missing file") {
    CHECK_THROWS_WITH(loader.load_file("/nonexistent/reach-plugin-x.so"),
                      Contains("cannot load plugin /nonexistent/reach-plugin-x.so: no such file"));
  }
  SECTION("a file that is not a shared library") {
    CHECK_THROWS_WITH(loader.load_file(fs::path(REACH_SOURCE_DIR) / "plugins/example/example.json"),
                      Contains("cannot load plugin") && Contains("example.json"));
  }
  SECTION("no entry point") {
    CHECK_THROWS_WITH(loader.load_file(module("bad-no-entry")),
                      Contains("has no entry point 'reach_register_plugin'"));
  }
  SECTION("another ABI version") {
    CHECK_THROWS_WITH(loader.load_file(module("bad-abi")),
                      Contains("was built for plugin ABI version 999, this reach has version " +
                               std::to_string(kPluginAbiVersion)));
  }
  SECTION("a type registered twice") {
    CHECK_THROWS_WITH(loader.load_file(module("bad-duplicate")),
                      Contains("set type 'box' is registered twice (by builtin and by duplicate)"));
    CHECK(registry.plugin("duplicate") == nullptr);
  }
  SECTION("an exception while registering") {
    CHECK_THROWS_WITH(loader.load_file(module("bad-throws")),
                      Contains("failed while registering: the plugin's configuration file is "
                               "missing"));
    CHECK(registry.find(TypeKind::Set, "half_registered") == nullptr);
  }
  CHECK(registry.all().size() == before);
}

namespace {

// A fresh directory under the system's temporary one, removed at the end of the test.
struct TempDir {
  TempDir() {
    path = fs::temp_directory_path() /
           ("reach-loader-test-" + std::to_string(::getpid()) + "-" + std::to_string(++count));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  fs::path path;
  static inline int count = 0;
};

}  // namespace

// Issue 30, item 5: dlopen maps a truncated library's segments beyond the end of the file, and
// touching them killed the process with SIGBUS (by --plugin and on REACH_PLUGIN_PATH alike).
TEST_CASE("A truncated plugin library is refused before it is loaded", "[plugin][loader][errors]") {
  Registry registry = builtin_registry();
  const auto before = registry.all().size();
  TempDir dir;
  const fs::path copy = dir.path / PluginLoader::file_name("example");
  const auto size = fs::file_size(module("example"));
  for (const std::uintmax_t keep :
       {std::uintmax_t{10}, std::uintmax_t{64}, size / 4, size / 2, size - 1}) {
    INFO("kept " << keep << " of " << size << " bytes");
    fs::copy_file(module("example"), copy, fs::copy_options::overwrite_existing);
    fs::resize_file(copy, keep);
    PluginLoader loader(registry, {dir.path});
    CHECK_THROWS_AS(loader.load_file(copy), PluginError);
    CHECK_THROWS_WITH(loader.load_file(copy),
                      Contains("cannot load plugin " + copy.string()) &&
                          (Contains("truncated") || Contains("not an ELF")));
    CHECK_THROWS_WITH(loader.require("example"), Contains("cannot load plugin " + copy.string()));
  }
  CHECK(registry.all().size() == before);
  CHECK(registry.plugin("example") == nullptr);
}

// Issue 30, item 17: "x/../ctor" was looked up as DIR/reach-plugin-x/../ctor.so, which loaded
// DIR/ctor.so (running its constructors) before the name was compared.
TEST_CASE("A plugin name that is not a plain name is refused before any file is looked up",
          "[plugin][loader][errors]") {
  Registry registry = builtin_registry();
  TempDir dir;
  fs::create_directories(dir.path / "reach-plugin-x");
  fs::copy_file(module("example"), dir.path / "ctor.so");
  PluginLoader loader(registry, {dir.path});
  for (const std::string name : {"x/../ctor", "..", "a/b", "", "-x", "x.so", "x\\y"}) {
    INFO(name);
    CHECK_THROWS_AS(loader.require(name), PluginError);
    CHECK_THROWS_WITH(loader.require(name), Contains("invalid plugin name"));
    CHECK_THROWS_WITH(PluginLoader::file_name(name), Contains("invalid plugin name"));
  }
  CHECK(registry.plugin("example") == nullptr);  // ctor.so was never loaded
  CHECK(PluginLoader::file_name("bad-no-entry_2") == "reach-plugin-bad-no-entry_2.so");
}

// Issue 30 (second round): a directory or a FIFO given as a plugin was "no such file"; a FIFO
// must be refused without being opened (open would wait for a writer).
TEST_CASE("A plugin path that is not a regular file says what it is", "[plugin][loader][errors]") {
  Registry registry = builtin_registry();
  TempDir dir;
  PluginLoader loader(registry, {dir.path});
  const fs::path sub = dir.path / "plugins.so";
  fs::create_directories(sub);
  CHECK_THROWS_AS(loader.load_file(sub), PluginError);
  CHECK_THROWS_WITH(loader.load_file(sub), Contains("is a directory, not a plugin library"));
  const fs::path fifo = dir.path / "fifo.so";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK_THROWS_WITH(loader.load_file(fifo), Contains("is a FIFO, not a plugin library"));
  CHECK_THROWS_WITH(loader.load_file(dir.path / "none.so"), Contains("no such file"));
}

// Issue 30 (second round): the message of a name with a NUL stopped at the NUL, and control
// characters reached the terminal; both are escaped as \uXXXX (JSON's spelling).
TEST_CASE("An invalid plugin name is escaped in its message", "[plugin][loader][errors]") {
  const std::string name("x\0y\x1b[31mRED", 11);
  CHECK_THROWS_WITH(PluginLoader::check_name(name),
                    Contains("invalid plugin name 'x\\u0000y\\u001b[31mRED'"));
}

TEST_CASE("Registry refuses inconsistent entries", "[plugin][registry][errors]") {
  Registry r = builtin_registry();
  CHECK_THROWS_WITH(
      r.add({.kind = TypeKind::Set,
             .name = "box",
             .factory = SetFactory([](const JsonNode&, BuildContext&) { return make_nothing(); })}),
      Contains("set type 'box' is registered twice"));
  CHECK_THROWS_WITH(r.add({.kind = TypeKind::Set,
                           .name = "wrong_factory",
                           .factory = NoiseFactory(
                               [](const JsonNode&, Index) -> Noise { return GaussianNoise{}; })}),
                    Contains("set type 'wrong_factory' has no factory of its kind"));
  CHECK_THROWS_WITH(
      r.add({.kind = TypeKind::Set,
             .name = "twice",
             .parameters = {{.name = "a"}, {.name = "a"}},
             .factory = SetFactory([](const JsonNode&, BuildContext&) { return make_nothing(); })}),
      Contains("declares parameter 'a' twice"));
}
