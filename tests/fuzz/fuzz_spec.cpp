// SPDX-License-Identifier: Apache-2.0
// libFuzzer target for the spec path: JSON text -> read -> build, with the built-in types and the
// surveillance plugin registered. Every bad input must end in one of libreach's own errors (the
// ones the CLI maps to exit codes 3-8); anything else (another exception type, a crash, a
// sanitizer report, a hang) is a finding. Builds are capped at a few megabytes so that a spec
// describing a large problem is refused by the memory guard rather than slowing the search, and
// specs that ask for more than 2.5*10^6 evader sample steps (samples x steps x evaders), or for
// density propagation of more than 4096 heading bins x steps x evaders, are read but not built:
// their cost is the work asked for, not a defect.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>
#include <typeinfo>

#include "reach/builtin/builtin_types.h"
#include "reach/core/error.h"
#include "reach/pipeline.h"
#include "reach/spec/spec.h"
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
// samples x (horizon + 1) x evaders of a surveillance section, as far as the JSON says.
double sampling_work(const nlohmann::json& j) {
  const auto* samples = j.contains("/surveillance/marginals/samples"_json_pointer)
                            ? &j.at("/surveillance/marginals/samples"_json_pointer)
                            : nullptr;
  const auto* horizon = j.contains("/objective/horizon"_json_pointer)
                            ? &j.at("/objective/horizon"_json_pointer)
                            : nullptr;
  const auto* evaders = j.contains("/surveillance/evaders"_json_pointer)
                            ? &j.at("/surveillance/evaders"_json_pointer)
                            : nullptr;
  const double m = samples && samples->is_number() ? samples->get<double>() : 1e5;
  const double n = horizon && horizon->is_number() ? horizon->get<double>() : 10;
  const double e = evaders && evaders->is_object() ? static_cast<double>(evaders->size()) : 1;
  double work = m * (n + 1) * e;
  // The density method: each step convolves up to (build limit / 72 bytes) point masses with a
  // turn of up to heading_bins taps. Counted as heading_bins x steps x evaders x 2.5*10^6 / 4096,
  // so that the examples' 256 bins over ten steps are built.
  const auto* method = j.contains("/surveillance/marginals/method"_json_pointer)
                           ? &j.at("/surveillance/marginals/method"_json_pointer)
                           : nullptr;
  if (method && method->is_string() && method->get<std::string>() == "density") {
    const auto* bins = j.contains("/surveillance/marginals/heading_bins"_json_pointer)
                           ? &j.at("/surveillance/marginals/heading_bins"_json_pointer)
                           : nullptr;
    const double b = bins && bins->is_number() ? bins->get<double>() : 256;
    work = std::max(work, b * (n + 1) * e * 2.5e6 / 4096);
  }
  return work;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  reach::BuildOptions options;
  options.memory_limit_bytes = 8.0 * 1024 * 1024;
  try {
    const auto document = reach::JsonDocument::parse(text, "fuzz.json");
    if (sampling_work(document.root().raw()) > 2.5e6) {
      (void)reach::read_spec(document, fuzz_registry());
      return 0;
    }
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
