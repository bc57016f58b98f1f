// SPDX-License-Identifier: Apache-2.0
// Plugins that must be refused, one MODULE each (tests/CMakeLists.txt picks the case with a
// compile definition): the loader's refusals are tested against real shared libraries.
#include <stdexcept>

#include <reach/core/error.h>
#include <reach/plugin/author.h>

namespace {

[[maybe_unused]] void declare(reach::Registry& r, const char* name) {
  r.add_plugin({name, "a plugin the loader must refuse", "0", ""});
}

}  // namespace

#if defined(REACH_BAD_NO_ENTRY)
// A shared library without the entry point.
extern "C" __attribute__((visibility("default"))) int not_a_plugin() {
  return 0;
}

#elif defined(REACH_BAD_ABI)
// Built for another ABI version: a hand-written entry point that reports 999.
extern "C" __attribute__((visibility("default"))) int reach_register_plugin(reach::Registry*, int) {
  return 999;
}

#elif defined(REACH_BAD_DUPLICATE)
// Registers a set type the host has already: "box".
void register_duplicate(reach::Registry& r) {
  declare(r, "duplicate");
  r.add({.kind = reach::TypeKind::Set,
         .name = "box",
         .summary = "a second box",
         .factory = reach::SetFactory(
             [](const reach::JsonNode&, reach::BuildContext&) { return reach::make_nothing(); })});
}
REACH_PLUGIN_ENTRY(register_duplicate)

#elif defined(REACH_BAD_THROWS)
// Throws while registering, after it has added a type (which must not reach the host).
void register_throws(reach::Registry& r) {
  declare(r, "throws");
  r.add({.kind = reach::TypeKind::Set,
         .name = "half_registered",
         .summary = "added before the exception",
         .factory = reach::SetFactory(
             [](const reach::JsonNode&, reach::BuildContext&) { return reach::make_nothing(); })});
  throw std::runtime_error("the plugin's configuration file is missing");
}
REACH_PLUGIN_ENTRY(register_throws)

#elif defined(REACH_BAD_DEVICE)
// Loads fine; its set type fails as a camera would while the problem is built: an error of the
// plugin's own kind, an ExternalError that names itself (exit code 8, "device error":
// tests/CMakeLists.txt cli.device_error_exit_code).
class CameraError : public reach::ExternalError {
 public:
  using reach::ExternalError::ExternalError;
  std::string_view label() const override { return "device error"; }
};

void register_device(reach::Registry& r) {
  r.add_plugin({"bad-device", "a set backed by a camera that does not answer", "0", ""});
  r.add({.kind = reach::TypeKind::Set,
         .name = "camera_offline",
         .summary = "a set read from a camera that does not answer",
         .factory = reach::SetFactory(
             [](const reach::JsonNode&, reach::BuildContext&) -> reach::StateSetPtr {
               throw CameraError("camera at 192.0.2.7:5000 does not answer (timeout 2 s)");
             })});
}
REACH_PLUGIN_ENTRY(register_device)
#endif
