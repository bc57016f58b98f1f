// SPDX-License-Identifier: Apache-2.0
// The entry point of the module reach-plugin-surveillance.so, which the reach command loads
// at run time (plugins/README.md). It registers exactly what register_plugin() registers.
#include "reach/surveillance/plugin.h"

REACH_PLUGIN_ENTRY(reach::surveillance::register_plugin)
