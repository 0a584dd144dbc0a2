// What a shader test run prints: one failure in GoogleTest's words, the values as GLSL literals,
// and the JSON report of a whole run.
#pragma once

#include <string>
#include <vector>

#include "shtest/runner.h"

namespace shadelab::shtest {

// A value the shader wrote, as GLSL would write it: "0.0400000028", "vec3(1, 0, 0)", "-3", "7u", "true".
std::string formatValue(uint32_t kind, const glm::uvec4& bits);

// One failure, GoogleTest style: "file:line: Failure" then what was expected and what came out.
std::string describeFailure(const ShtestFile& file, const TestCase& tc, const Failure& failure);

// The failures of one case, with the count of those the result buffer had no room for.
std::string describeCase(const ShtestFile& file, const CaseResult& result, uint32_t recordsPerCase);

struct FileReport {
  const ShtestFile* file = nullptr;
  const CompiledFile* compiled = nullptr;  // null: not compiled (parse errors, or --list)
  FileRun run;
};

// The JSON report (--json): device, totals, and per file its compile times and per case status,
// time and failures (file, line, expression, actual, expected, tolerance, grid index).
std::string jsonReport(const std::vector<FileReport>& files, const std::string& device, double totalMs);

}  // namespace shadelab::shtest
