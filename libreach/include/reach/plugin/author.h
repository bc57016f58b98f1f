// SPDX-License-Identifier: Apache-2.0
// Everything a plugin author includes: the registry and its factory types, the build context,
// the model interface, spec-reading helpers with pointer errors, sets and noise, the errors.
//
// A plugin is a shared library (a CMake MODULE) that defines one entry point with
//
//   void register_my_types(reach::Registry& registry) {
//     registry.add_plugin({"example", "what it adds", "1.0"});
//     registry.add({.kind = reach::TypeKind::NoiseDistribution, .name = "triangular", ...});
//   }
//   REACH_PLUGIN_ENTRY(register_my_types)
//
// The host calls it with its registry and its ABI version; on another version the entry point
// registers nothing and the host refuses the plugin. plugins/README.md is the full contract.
#pragma once

#include "reach/core/error.h"
#include "reach/json/json_node.h"
#include "reach/json/read_helpers.h"
#include "reach/model/noise.h"
#include "reach/plugin/build_context.h"
#include "reach/plugin/model_definition.h"
#include "reach/plugin/registry.h"
#include "reach/sets/state_set.h"

/// The name of the entry point the host looks up with dlsym.
#define REACH_PLUGIN_ENTRY_NAME "reach_register_plugin"

/// Defines the plugin's entry point, `int reach_register_plugin(reach::Registry*, int)`: it
/// returns the ABI version the plugin was built for, and registers only if the host's matches.
#define REACH_PLUGIN_ENTRY(register_function)                                  \
  extern "C" __attribute__((visibility("default"))) int reach_register_plugin( \
      ::reach::Registry* registry, int host_abi_version) {                     \
    if (registry != nullptr && host_abi_version == ::reach::kPluginAbiVersion) \
      register_function(*registry);                                            \
    return ::reach::kPluginAbiVersion;                                         \
  }
