// SPDX-License-Identifier: Apache-2.0
// The JSON Schema of specs and the type documentation, generated from the registry (every
// built-in type and every loaded plugin's) and from the document tables of io/spec.h: the
// rules are written once, in the parameter schemas, and these are views of them.
//   `reach schema`            -> spec_json_schema()   (docs/schema/reach-spec.schema.json)
//   `reach describe [K [N]]`  -> describe_types()
//   `reach describe --markdown` -> types_markdown()   (docs/types.md)
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "reach/plugin/registry.h"

namespace reach {

nlohmann::json spec_json_schema(const Registry& registry);

/// Plain-text docs: every kind (no kind), one kind's types, or one type's parameters. Throws
/// SpecError-free std::invalid_argument naming the known kinds/types for an unknown one.
std::string describe_types(const Registry& registry, std::optional<TypeKind> kind = std::nullopt,
                           const std::string& name = "");

/// The reference page of every type, in Markdown.
std::string types_markdown(const Registry& registry);

}  // namespace reach
