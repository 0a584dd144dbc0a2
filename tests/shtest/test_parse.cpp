// The .shtest parser on its own (no device): what it finds, what it rewrites, and where it reports
// bad input.
#include <gtest/gtest.h>

#include "shtest/filter.h"
#include "shtest/parse.h"

using namespace shadelab::shtest;

namespace {

std::string errorsOf(const ShtestFile& f)
{
  std::string s;
  for (const SourceError& e : f.errors)
    s += e.toString() + "\n";
  return s;
}

int lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

}  // namespace

TEST(ShtestParse, FindsCasesAndExpectationsWithTheirLines)
{
  const ShtestFile f = parseShtest("t.shtest",
                                   "#include \"common/math.glsl\"\n"
                                   "TEST(fresnel, normal_incidence) {\n"
                                   "  EXPECT_NEAR(f(1.0,\n 1.5), 0.04, 1e-6);\n"
                                   "}\n"
                                   "// TEST(commented, out) {}\n"
                                   "TEST_GRID(fresnel, bounded, 256) { ASSERT_GE(g(i), 0.0); }\n");
  ASSERT_TRUE(f.errors.empty()) << errorsOf(f);
  ASSERT_EQ(f.cases.size(), 2u);
  EXPECT_EQ(f.cases[0].fullName(), "fresnel.normal_incidence");
  EXPECT_EQ(f.cases[0].line, 2);
  EXPECT_FALSE(f.cases[0].isGrid);
  EXPECT_EQ(f.cases[1].grid, 256u);
  EXPECT_EQ(f.cases[1].line, 7);
  ASSERT_EQ(f.expectations.size(), 2u);
  EXPECT_EQ(f.expectations[0].line, 3);
  EXPECT_EQ(f.expectations[0].args, (std::vector<std::string>{"f(1.0, 1.5)", "0.04", "1e-6"}));
  EXPECT_EQ(f.expectations[1].macroName(), "ASSERT_GE");
  EXPECT_EQ(lines(f.body), 7) << "the rewrite must keep every line where it was";
  EXPECT_NE(f.body.find("slExpectNear(0u, f(1.0,\n 1.5), 0.04, 1e-6)"), std::string::npos) << f.body;
  EXPECT_NE(f.body.find("if (slExpectGe(1u, g(i), 0.0)) {} else return;"), std::string::npos) << f.body;
  EXPECT_NE(f.body.find("void slCase1(const int i, const uint ui)"), std::string::npos);
}

TEST(ShtestParse, UnknownMacroIsReportedAtItsLine)
{
  const ShtestFile f = parseShtest("t.shtest", "TEST(a, b) {\n\n  EXPECT_FOO(1, 2);\n}\n");
  ASSERT_EQ(f.errors.size(), 1u);
  EXPECT_EQ(f.errors[0].line, 3);
  EXPECT_NE(f.errors[0].text.find("unknown expectation macro EXPECT_FOO"), std::string::npos);
  EXPECT_NE(f.errors[0].text.find("EXPECT_NEAR_REL"), std::string::npos) << "lists the known ones";
}

TEST(ShtestParse, BadInputIsReportedAtTheLine)
{
  struct Case {
    const char* text;
    int line;
    const char* message;
  } cases[] = {
    {"TEST(a, b) {\n  EXPECT_NEAR(1.0, 2.0);\n}\n", 2, "takes 3 arguments"},
    {"TEST(a, b) {}\nTEST(a, b) {}\n", 2, "duplicate case a.b"},
    {"\nTEST_GRID(a, b, n) {}\n", 2, "integer literal"},
    {"TEST_GRID(a, b, 0) {}\n", 1, "integer literal"},
    {"TEST(a, b) {\n  if (x) {\n", 2, "never closed"},
    {"TEST_F(a, b) {}\n", 1, "unknown case macro TEST_F"},
    {"#if 0\nTEST(a, b) {}\n#endif\n", 2, "#if"},
    {"TEST(a, b)\nfloat x;\n", 1, "followed by its body"},
    {"TEST(a-b, c) {}\n", 1, "not a valid suite or case name"},
    {"void f() {}\nEXPECT_TRUE(true);\n", 2, "outside a function"},
    {"#define CHECK(x) EXPECT_TRUE(x)\n", 1, "#define"},
    {"TEST(a, b) { EXPECT_EQ(1, ); }\n", 1, "EXPECT_EQ: argument 2 is empty"},
  };
  for (const Case& c : cases) {
    const ShtestFile f = parseShtest("t.shtest", c.text);
    ASSERT_FALSE(f.errors.empty()) << c.text;
    EXPECT_EQ(f.errors[0].line, c.line) << c.text << errorsOf(f);
    EXPECT_NE(f.errors[0].text.find(c.message), std::string::npos) << c.text << errorsOf(f);
  }
}

TEST(ShtestParse, LoopsGetAGuard)
{
  const ShtestFile f = parseShtest("t.shtest",
                                   "TEST(a, b) {\n  for (int k = 0; k < 3; ++k) {}\n  while (x)\n    y();\n"
                                   "  do { } while (z);\n  for (;;) break;\n}\n");
  ASSERT_TRUE(f.errors.empty()) << errorsOf(f);
  EXPECT_NE(f.body.find("for (int k = 0; slLoopGuard(0u) && ( k < 3); ++k)"), std::string::npos) << f.body;
  EXPECT_NE(f.body.find("while ( slLoopGuard(1u) && (x))"), std::string::npos) << f.body;
  EXPECT_NE(f.body.find("while ( slLoopGuard(2u) && (z));"), std::string::npos) << f.body;
  EXPECT_NE(f.body.find("for (; slLoopGuard(3u);)"), std::string::npos) << f.body;
  EXPECT_EQ(f.expectations.size(), 4u);
  EXPECT_EQ(f.expectations[1].line, 3);
}

TEST(ShtestParse, GeneratedShaderPointsBackAtTheFile)
{
  const ShtestFile f = parseShtest("dir/t.shtest", "#extension GL_EXT_foo : enable\nTEST(a, b) { EXPECT_TRUE(true); }\n");
  const std::string s = generateShader(f);
  EXPECT_EQ(s.rfind("#version 460\n#extension GL_EXT_foo : enable\n", 0), 0u) << s;
  EXPECT_NE(s.find("#line 1 \"dir/t.shtest\"\n\nvoid slCase0"), std::string::npos) << s;
  EXPECT_NE(s.find("case 0u: slCase0(int(index), index); break;"), std::string::npos);
}

// A program of some cases leaves the others' functions out, keeping every line where it was; a
// case whose body holds a directive stays (its #define may be used further down).
TEST(ShtestParse, ProgramOfSomeCasesLeavesTheOthersOut)
{
  const ShtestFile f = parseShtest("t.shtest",
                                   "float helper() { return 1.0; }\n"
                                   "TEST(a, zero) {\n  EXPECT_TRUE(true);\n}\n"
                                   "TEST(a, one) {\n#define ONE 1\n  EXPECT_EQ(ONE, 1);\n}\n"
                                   "TEST(a, two) { for (int k = 0; k < 2; ++k) { EXPECT_GE(helper(), 0.0); } }\n");
  ASSERT_TRUE(f.errors.empty());
  ASSERT_EQ(f.cases.size(), 3u);
  EXPECT_GT(f.cases[0].end, f.cases[0].begin);
  EXPECT_EQ(f.cases[1].end, 0u);  // holds #define
  const std::string s = generateShader(f, {2});
  EXPECT_EQ(s.find("void slCase0"), std::string::npos) << s;
  EXPECT_NE(s.find("void slCase1"), std::string::npos) << s;
  EXPECT_NE(s.find("void slCase2"), std::string::npos) << s;
  EXPECT_NE(s.find("float helper()"), std::string::npos) << s;
  EXPECT_NE(s.find("case 0u: slCase2(int(index), index); break;"), std::string::npos) << s;
  EXPECT_EQ(s.find("case 1u:"), std::string::npos) << s;
  // Same line numbers: case two's header is on line 9 of the file either way.
  auto lineOf = [](const std::string& text, const std::string& what) {
    const size_t at = text.find(what), first = text.find("#line 1 \"t.shtest\"\n");
    return std::count(text.begin() + long(first), text.begin() + long(at), '\n');
  };
  EXPECT_EQ(lineOf(s, "void slCase2"), lineOf(generateShader(f), "void slCase2"));
  EXPECT_EQ(lineOf(s, "void slCase2"), 9);
}

TEST(ShtestFilter, GoogleTestSyntax)
{
  EXPECT_TRUE(filterMatches("", "a.b"));
  EXPECT_TRUE(filterMatches("a.*", "a.b"));
  EXPECT_FALSE(filterMatches("a.*", "ab.c"));
  EXPECT_TRUE(filterMatches("x.*:a.?", "a.b"));
  EXPECT_FALSE(filterMatches("*-a.b", "a.b"));
  EXPECT_TRUE(filterMatches("-a.b", "a.c"));
  EXPECT_TRUE(filterMatches("*bound*", "fresnel.bounded"));
}
