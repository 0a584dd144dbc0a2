// The expectation macros of .shtest files: their names, arity and the GLSL overload set each one
// becomes (shaders/shtest/runtime.glsl). EXPECT_* records a failure and goes on; ASSERT_* also
// returns from the case function.
#pragma once

#include <span>
#include <string>
#include <string_view>

namespace shadelab::shtest {

enum class ExpectOp { True, False, Eq, Ne, Lt, Le, Gt, Ge, Near, NearRel, Ulp, LoopBound };

struct MacroInfo {
  ExpectOp op;
  std::string_view suffix;        // "NEAR_REL": EXPECT_NEAR_REL and ASSERT_NEAR_REL
  std::string_view glslFunction;  // "slExpectNearRel"
  std::string_view arguments;     // "actual, expected, relative_tolerance", for arity errors
  int arity;
};

// Every expectation kind, in the order the docs list them.
std::span<const MacroInfo> allMacros();

// Not a macro: the guard the runner puts in every loop of a .shtest file (its failure: the loop ran
// past the iteration bound).
const MacroInfo& loopBound();

// The macro named `name` (EXPECT_... or ASSERT_...), or nullptr. `isAssert` says which prefix it had.
const MacroInfo* findMacro(std::string_view name, bool* isAssert = nullptr);

// "EXPECT_TRUE, EXPECT_FALSE, ..." for error messages.
std::string macroList();

// Compiler messages name the GLSL overloads (slExpectNear); put the macro names back (EXPECT_NEAR).
std::string withMacroNames(std::string message);

}  // namespace shadelab::shtest
