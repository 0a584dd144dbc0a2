// .shtest files: GLSL with TEST(suite, name) { ... } and TEST_GRID(suite, name, N) { ... } cases
// and EXPECT_* / ASSERT_* expectations. The parser finds the cases and expectations before the GLSL
// preprocessor runs, and rewrites them in place (same line count), so every compiler message and
// every failure points at the .shtest line.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "shtest/expectation.h"

namespace shadelab::shtest {

// An error in a .shtest file, at the line the user wrote.
struct SourceError {
  std::string file;
  int line = 0;
  std::string text;
  std::string toString() const;  // "file:line: error: text"
};

struct TestCase {
  std::string suite, name;
  uint32_t grid = 1;  // TEST_GRID's N; 1 for TEST
  bool isGrid = false;
  int line = 0;  // of the TEST / TEST_GRID keyword
  // Where the case's function lies in ShtestFile::body, so that a program of other cases can leave
  // it out; end == 0 for a case that must stay in every program (its body holds a directive).
  size_t begin = 0, end = 0;
  std::string fullName() const { return suite + "." + name; }
};

struct Expectation {
  uint32_t id = 0;  // index into ShtestFile::expectations; the shader writes only this
  const MacroInfo* macro = nullptr;
  bool isAssert = false;
  int line = 0;
  std::vector<std::string> args;  // each argument as written, whitespace collapsed
  std::string macroName() const;  // "EXPECT_NEAR"
};

struct ShtestFile {
  std::string path;  // as given; names the file in messages and in #line
  std::vector<TestCase> cases;
  std::vector<Expectation> expectations;
  std::vector<std::string> extensions;  // #extension lines, hoisted above the runtime
  std::string body;                     // the text with cases and expectations rewritten
  std::vector<SourceError> errors;      // non-empty: do not compile
};

// Largest TEST_GRID count (one invocation per index).
inline constexpr uint32_t kMaxGrid = 1u << 24;

// Never throws on bad input: problems come back in `errors`, each at its line.
ShtestFile parseShtest(std::string path, std::string_view text);

// Reads and parses a file; an unreadable file is an error in the result.
ShtestFile loadShtest(const std::string& path);

// The compute shader of a parsed file: #version, hoisted extensions, the runtime, then the body
// under `#line 1 "path"`, then main(), which calls the case named by the push constant: the k-th
// of `cases` (indices into file.cases) for push value k. The other cases' functions are left out
// (blank lines in their place, so every line keeps its number).
std::string generateShader(const ShtestFile& file, const std::vector<size_t>& cases);
// Every case, push value k for case k (what `shadelab test --print-glsl` prints).
std::string generateShader(const ShtestFile& file);

}  // namespace shadelab::shtest
