// SPDX-License-Identifier: Apache-2.0
// The generated JSON Schema covers every registered type, and the reader checks nodes against
// the same parameters (the schema's validation of the examples is tests/schema/validate.py).
#include <catch2/catch.hpp>

#include "../support/load.h"
#include "reach/core/error.h"
#include "reach/spec/schema.h"

using namespace reach;
using Catch::Matchers::Contains;

TEST_CASE("Every registered type appears in the generated schema", "[io][schema]") {
  // With the plugins of the build tree loaded, as `reach --plugin ... schema` does.
  const bool surveillance = test::require_plugin("surveillance");
  const Registry& r = test::registry();
  const auto schema = spec_json_schema(r);
  const auto& defs = schema["$defs"];
  Index types = 0;
  for (const TypeEntry* e : r.all()) {
    const std::string def = std::string(to_string(e->kind)) + "." + e->name;
    INFO(def);
    REQUIRE(defs.contains(def));
    for (const auto& p : e->parameters)
      CHECK(defs[def]["properties"].contains(p.name));
    if (e->kind != TypeKind::Section) {
      bool listed = false;
      for (const auto& ref : defs[std::string(to_string(e->kind))]["anyOf"])
        listed = listed || ref["$ref"] == "#/$defs/" + def;
      CHECK(listed);
    } else {
      CHECK(schema["properties"].contains(e->name));
    }
    ++types;
  }
  CHECK(types >= 25);
  // The plugin's type, registered like the built-in ones.
  if (surveillance) CHECK(defs.contains("set.visible"));
}

TEST_CASE("describe documents kinds, types and parameters", "[io][schema]") {
  const bool surveillance = test::require_plugin("surveillance");
  const Registry& r = test::registry();
  CHECK_THAT(describe_types(r), Contains("noise types:") && Contains("  gaussian"));
  if (surveillance)
    CHECK_THAT(describe_types(r, TypeKind::Set),
               Contains("visible: ") && Contains("[surveillance]"));
  CHECK_THAT(describe_types(r, TypeKind::Set, "ball"),
             Contains("radius: a number, > 0, required") && Contains("the radius"));
  CHECK_THROWS_WITH(describe_types(r, TypeKind::Set, "cube"), Contains("no set type 'cube'"));
}

TEST_CASE("Nodes are checked against their entry's parameters", "[io][schema][errors]") {
  auto spec = [](nlohmann::json target) {
    return nlohmann::json{
        {"model",
         {{"type", "grid"},
          {"state", {{{"name", "x"}, {"lo", 0}, {"hi", 1}, {"cells", 4}}}},
          {"dynamics", {{"type", "affine"}, {"A", {{1}}}, {"noise", {{"type", "none"}}}}}}},
        {"objective",
         {{"type", "reach"}, {"optimize", "max"}, {"horizon", 1}, {"target", target}}}};
  };
  auto fails = [&](nlohmann::json target, const std::string& text) {
    CHECK_THROWS_WITH(test::load_json(spec(target), "t.json"), Contains(text));
  };
  fails({{"type", "ball"}, {"center", {{"x", 0.5}}}, {"radius", 0.2}, {"radius2", 1}},
        "t.json: at /objective/target/radius2: unknown field 'radius2' of set type \"ball\" "
        "(allowed here: type, center, radius)");
  fails({{"type", "ball"}, {"center", {{"x", 0.5}}}, {"radius", "big"}},
        "at /objective/target/radius: expected a number > 0, got the string \"big\"");
  fails({{"type", "ball"}, {"center", {{"x", 0.5}}}},
        "at /objective/target: missing required field 'radius' of set type \"ball\"");
  fails({{"type", "union"}, {"of", nlohmann::json::array()}},
        "at /objective/target/of: expected a non-empty array of sets");
  fails({{"type", "complement"}, {"of", {{"type", "box"}, {"bounds", {{"x", {0, 1}}}}, {"lo", 1}}}},
        "at /objective/target/of/lo: unknown field 'lo' of set type \"box\"");
  // Nesting is limited before it can exhaust the stack.
  nlohmann::json deep = {{"type", "nothing"}};
  for (int i = 0; i < 300; ++i)
    deep = {{"type", "complement"}, {"of", deep}};
  fails(deep, "nested more than 200 levels deep");
}
