// libFuzzer target for the spec path: JSON text -> read -> build, with the built-in types and the
// surveillance plugin registered. Every bad input must end in one of libreach's own errors (the
// ones the CLI maps to exit codes 3-8); anything else (another exception type, a crash, a
// sanitizer report, a hang) is a finding. Builds are capped at a few megabytes so that a spec
// describing a large problem is refused by the memory guard rather than slowing the search.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string_view>
#include <typeinfo>

#include "reach/build/builtin_types.h"
#include "reach/build/pipeline.h"
#include "reach/core/error.h"
#include "reach/surveillance/plugin.h"

namespace {
reach::Registry& fuzz_registry() {
  static reach::Registry registry = [] {
    reach::Registry r = reach::builtin_registry();
    reach::surveillance::register_plugin(r);
    return r;
  }();
  return registry;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  reach::BuildOptions options;
  options.memory_limit_bytes = 8.0 * 1024 * 1024;
  try {
    const auto document = reach::JsonDocument::parse(text, "fuzz.json");
    const auto loaded = reach::load_problem(document, fuzz_registry(), nullptr, options);
    (void)loaded;
  } catch (const reach::Error&) {
    // A clear refusal: what every bad input should get.
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_spec: escaped as %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
