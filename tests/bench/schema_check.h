// A small JSON Schema checker for the bench report's schema: the keywords docs/bench.schema.json
// uses (type, required, properties, items, enum, const, minimum, oneOf, $ref to #/$defs/...).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace shadelab::testing {

// Every violation of `schema` by `value`, as "path: what"; empty when it validates.
std::vector<std::string> checkSchema(const nlohmann::json& schema, const nlohmann::json& value);

// docs/bench.schema.json (SHADELAB_BENCH_SCHEMA), parsed; a failed expectation when it is missing.
nlohmann::json benchSchema();

}  // namespace shadelab::testing
