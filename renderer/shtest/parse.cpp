#include "shtest/parse.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <sstream>

#include "shader/glsl_lexer.h"

namespace shadelab::shtest {
namespace {

bool isIdentifier(std::string_view s)
{
  return !s.empty() && isGlslIdentifierStart(s[0]) && std::all_of(s.begin(), s.end(), isGlslIdentifierChar);
}

std::string collapse(std::string_view s)
{
  std::string out;
  bool space = false;
  for (char c : s) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += c;
  }
  return out;
}

int newlines(std::string_view s) { return int(std::count(s.begin(), s.end(), '\n')); }

// A parenthesised argument list: where it opens and closes, and each top-level argument.
struct Call {
  bool found = false;  // the next token after the name is '('
  size_t open = 0, close = 0;
  std::vector<std::string_view> args;
  std::string error;
};

// Single-pass rewriter: copies the text to `out`, replacing case headers and expectations, and
// keeps the line count identical so no #line is needed inside the body.
class Parser {
public:
  Parser(ShtestFile& file, std::string_view src) : f_(file), src_(src) {}

  void run()
  {
    using Kind = GlslToken::Kind;
    while (pos_ < src_.size()) {
      const GlslToken t = glslTokenAt(src_, pos_, atLineStart_);
      const size_t end = pos_ + t.text.size();
      switch (t.kind) {
        case Kind::Newline: atLineStart_ = true; [[fallthrough]];
        case Kind::Space:
          emit(t.text);
          pos_ = end;
          break;
        case Kind::Comment:
          if (t.unterminated) error(line_, "unterminated /* comment");
          emit(t.text);
          pos_ = end;
          break;
        case Kind::Directive: directive(t.text); break;
        case Kind::Identifier:
          atLineStart_ = false;
          identifier(t.text, end);
          break;
        case Kind::Number:
        case Kind::Punctuation:
        case Kind::End:
          atLineStart_ = false;
          if (t.text == "{") {
            openBraces_.push_back(line_);
          } else if (t.text == "}") {
            if (openBraces_.empty())
              error(line_, "'}' without a matching '{'");
            else
              openBraces_.pop_back();
          }
          emit(t.text);
          pos_ = end;
          if (t.text == "}" && openBraces_.empty() && openCase_) {
            if (!caseHasDirective_) f_.cases.back().end = out_.size();
            openCase_ = false;
          }
          break;
      }
    }
    if (!openBraces_.empty()) error(openBraces_.back(), "'{' is never closed");
    f_.body = std::move(out_);
  }

private:
  void error(int line, std::string text) { f_.errors.push_back({f_.path, line, std::move(text)}); }

  void emit(std::string_view s)
  {
    out_ += s;
    line_ += newlines(s);
  }

  // A preprocessor line (with its backslash continuations, up to a comment).
  void directive(std::string_view text)
  {
    GlslLexer words(text.substr(1));
    const GlslToken first = words.nextSignificant();
    const std::string_view name = first.kind == GlslToken::Kind::Identifier ? first.text : std::string_view();
    const int startLine = line_;
    caseHasDirective_ = caseHasDirective_ || openCase_;
    if (name == "version") {
      out_.append(size_t(newlines(text)), '\n');  // generateShader writes #version first
      line_ += newlines(text);
    } else if (name == "extension") {
      f_.extensions.emplace_back(text);  // must precede the runtime's declarations
      line_ += newlines(text);
      out_.append(size_t(newlines(text)), '\n');
    } else {
      if (name == "if" || name == "ifdef" || name == "ifndef")
        ++conditionalDepth_;
      else if (name == "endif" && conditionalDepth_ > 0)
        --conditionalDepth_;
      else if (name == "define" &&
               (text.find("EXPECT_") != std::string_view::npos || text.find("ASSERT_") != std::string_view::npos))
        error(startLine,
              "expectations cannot be written inside #define (their line and text would be lost); "
              "use a helper function instead");
      emit(text);
    }
    pos_ += text.size();
  }

  void skipSpaceAndComments(size_t& p) const
  {
    for (GlslToken t; (t = glslTokenAt(src_, p, false)).kind == GlslToken::Kind::Space || t.kind == GlslToken::Kind::Newline ||
                      t.kind == GlslToken::Kind::Comment;)
      p += t.text.size();
  }

  Call call(size_t p) const
  {
    Call c;
    skipSpaceAndComments(p);
    if (p >= src_.size() || src_[p] != '(') return c;
    c.found = true;
    c.open = p;
    int depth = 0;
    size_t argStart = p + 1;
    for (++p; p < src_.size(); ++p) {
      const char ch = src_[p];
      if (src_.substr(p, 2) == "//" || src_.substr(p, 2) == "/*") {
        size_t q = p;
        skipSpaceAndComments(q);
        p = q - 1;
      } else if (ch == '(' || ch == '[' || ch == '{') {
        ++depth;
      } else if (ch == ')' || ch == ']' || ch == '}') {
        if (depth == 0) {
          if (ch != ')') {
            c.error = std::string("unexpected '") + ch + "' in the argument list";
            return c;
          }
          c.close = p;
          const std::string_view last = src_.substr(argStart, p - argStart);
          if (!c.args.empty() || !collapse(last).empty()) c.args.push_back(last);
          return c;
        }
        --depth;
      } else if (ch == ',' && depth == 0) {
        c.args.push_back(src_.substr(argStart, p - argStart));
        argStart = p + 1;
      }
    }
    c.error = "the argument list is never closed with ')'";
    return c;
  }

  void identifier(std::string_view name, size_t end)
  {
    if (name == "TEST" || name == "TEST_GRID")
      testCase(name, end);
    else if (name.starts_with("EXPECT_") || name.starts_with("ASSERT_"))
      expectation(name, end);
    else if ((name == "while" || name == "for") && !openBraces_.empty())
      loop(name, end);
    else if (name.starts_with("TEST_") && openBraces_.empty() && call(end).found) {
      error(line_, "unknown case macro " + std::string(name) + ": cases are TEST(suite, name) and TEST_GRID(suite, name, N)");
      emit(name);
      pos_ = end;
    } else {
      emit(name);
      pos_ = end;
    }
  }

  void copyName(std::string_view name, size_t end)
  {
    emit(name);
    pos_ = end;
  }

  void testCase(std::string_view keyword, size_t end)
  {
    const int line = line_;
    const bool grid = keyword == "TEST_GRID";
    const Call c = call(end);
    if (!c.found) return copyName(keyword, end);  // a variable named TEST, say
    if (!openBraces_.empty()) {
      error(line, std::string(keyword) + " inside a function or block; cases are declared at file scope");
      return copyName(keyword, end);
    }
    if (conditionalDepth_ > 0) {
      error(line, std::string(keyword) + " inside #if/#ifdef is not supported: cases are found before preprocessing");
      return copyName(keyword, end);
    }
    if (!c.error.empty()) {
      error(line, std::string(keyword) + ": " + c.error);
      return copyName(keyword, end);
    }
    const size_t arity = grid ? 3 : 2;
    if (c.args.size() != arity) {
      error(line, grid ? "TEST_GRID takes (suite, name, N); got " + std::to_string(c.args.size()) + " arguments"
                       : "TEST takes (suite, name); got " + std::to_string(c.args.size()) + " arguments");
      return copyName(keyword, end);
    }
    TestCase tc;
    tc.suite = collapse(c.args[0]);
    tc.name = collapse(c.args[1]);
    tc.isGrid = grid;
    tc.line = line;
    bool ok = true;
    for (const std::string* part : {&tc.suite, &tc.name}) {
      if (!isIdentifier(*part)) {
        error(line, std::string(keyword) + ": '" + *part + "' is not a valid suite or case name (letters, digits, _)");
        ok = false;
      }
    }
    if (grid) {
      const std::string n = collapse(c.args[2]);
      unsigned long long value = 0;
      size_t used = 0;
      try {
        value = std::stoull(n, &used, 0);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used < n.size() && (n.substr(used) == "u" || n.substr(used) == "U")) used = n.size();
      if (used == 0 || used != n.size() || value < 1 || value > kMaxGrid) {
        error(line, "TEST_GRID count must be an integer literal from 1 to " + std::to_string(kMaxGrid) + ", got '" + n + "'");
        ok = false;
      }
      tc.grid = uint32_t(value);
    }
    if (ok) {
      if (auto [it, inserted] = names_.emplace(tc.fullName(), line); !inserted) {
        error(line, "duplicate case " + tc.fullName() + " (first declared at line " + std::to_string(it->second) + ")");
        ok = false;
      }
    }
    size_t brace = c.close + 1;
    skipSpaceAndComments(brace);
    if (ok && (brace >= src_.size() || src_[brace] != '{')) {
      error(line, std::string(keyword) + "(" + tc.suite + ", " + tc.name + ") must be followed by its body in { }");
      ok = false;
    }
    if (!ok) return copyName(keyword, end);
    // `i` (int) and `ui` (uint) are the grid index; a plain TEST sees 0.
    tc.begin = out_.size();
    openCase_ = true;
    caseHasDirective_ = false;
    out_ += "void slCase" + std::to_string(f_.cases.size()) + "(const int i, const uint ui)";
    const int skipped = newlines(src_.substr(pos_, brace - pos_));
    out_.append(size_t(skipped), '\n');
    line_ += skipped;
    pos_ = brace;
    f_.cases.push_back(std::move(tc));
  }

  // Every loop of the file gets a guard in its condition that counts the invocation's iterations:
  //   while (c)  ->  while (slLoopGuard(Ku) && (c))      (a do-while's tail too)
  //   for (a; c; b)  ->  for (a; slLoopGuard(Ku) && (c); b)
  void loop(std::string_view keyword, size_t end)
  {
    const Call c = call(end);
    if (!c.found || !c.error.empty()) return copyName(keyword, end);
    size_t condBegin = c.open + 1, condEnd = c.close;
    if (keyword == "for") {
      std::vector<size_t> semicolons;
      int depth = 0;
      for (size_t p = c.open + 1; p < c.close; ++p) {
        const char ch = src_[p];
        depth += (ch == '(' || ch == '[' || ch == '{') - (ch == ')' || ch == ']' || ch == '}');
        if (ch == ';' && depth == 0) semicolons.push_back(p);
      }
      if (semicolons.size() != 2) return copyName(keyword, end);  // glslang reports the malformed for
      condBegin = semicolons[0] + 1;
      condEnd = semicolons[1];
    }
    Expectation e;
    e.id = uint32_t(f_.expectations.size());
    e.macro = &loopBound();
    e.line = line_;
    f_.expectations.push_back(e);
    const std::string guard = " slLoopGuard(" + std::to_string(e.id) + "u)";
    emit(src_.substr(pos_, condBegin - pos_));  // keyword, '(' and a for's initialiser
    const std::string_view cond = src_.substr(condBegin, condEnd - condBegin);
    if (collapse(cond).empty()) {
      out_ += guard;
      emit(cond);
    } else {
      out_ += guard + " && (";
      emit(cond);
      out_ += ")";
    }
    emit(src_.substr(condEnd, c.close + 1 - condEnd));
    pos_ = c.close + 1;
  }

  void expectation(std::string_view name, size_t end)
  {
    const int line = line_;
    bool isAssert = false;
    const MacroInfo* macro = findMacro(name, &isAssert);
    if (!macro) {
      error(line, "unknown expectation macro " + std::string(name) + "; known: " + macroList());
      return copyName(name, end);
    }
    const Call c = call(end);
    if (!c.found) {
      error(line, std::string(name) + " must be called: " + std::string(name) + "(" + std::string(macro->arguments) + ")");
      return copyName(name, end);
    }
    if (!c.error.empty()) {
      error(line, std::string(name) + ": " + c.error);
      return copyName(name, end);
    }
    if (openBraces_.empty()) {
      error(line, std::string(name) + " outside a function: expectations go in a TEST body or a function it calls");
      return copyName(name, end);
    }
    if (int(c.args.size()) != macro->arity) {
      error(line, std::string(name) + " takes " + std::to_string(macro->arity) + " argument" + (macro->arity > 1 ? "s" : "") +
                    " (" + std::string(macro->arguments) + "), got " + std::to_string(c.args.size()));
      return copyName(name, end);
    }
    Expectation e;
    e.id = uint32_t(f_.expectations.size());
    e.macro = macro;
    e.isAssert = isAssert;
    e.line = line;
    for (std::string_view a : c.args) {
      e.args.push_back(collapse(a));
      if (e.args.back().empty()) {
        error(line, std::string(name) + ": argument " + std::to_string(e.args.size()) + " is empty");
        return copyName(name, end);
      }
    }
    // ASSERT_X(...); becomes `if (check) {} else return;`: safe under an unbraced if/else.
    const std::string head = std::string(macro->glslFunction) + "(" + std::to_string(e.id) + "u, ";
    out_ += isAssert ? "if (" + head : head;
    const int skipped = newlines(src_.substr(end, c.open - end));
    out_.append(size_t(skipped), '\n');
    line_ += skipped;
    emit(src_.substr(c.open + 1, c.close - c.open - 1));
    out_ += isAssert ? ")) {} else return" : ")";
    pos_ = c.close + 1;
    f_.expectations.push_back(std::move(e));
  }

  ShtestFile& f_;
  std::string_view src_;
  std::string out_;
  size_t pos_ = 0;
  int line_ = 1;
  bool atLineStart_ = true;
  int conditionalDepth_ = 0;
  std::vector<int> openBraces_;    // line of each '{' not yet closed
  bool openCase_ = false;          // the last case's body has not been closed yet
  bool caseHasDirective_ = false;  // ... and holds a preprocessor directive
  std::map<std::string, int> names_;
};

}  // namespace

std::string SourceError::toString() const
{
  return file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": error: " + text;
}

std::string Expectation::macroName() const
{
  if (macro->op == ExpectOp::LoopBound) return "loop bound";
  return std::string(isAssert ? "ASSERT_" : "EXPECT_") + std::string(macro->suffix);
}

ShtestFile parseShtest(std::string path, std::string_view text)
{
  ShtestFile f;
  f.path = std::move(path);
  Parser(f, text).run();
  return f;
}

ShtestFile loadShtest(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    ShtestFile f;
    f.path = path;
    f.errors.push_back({path, 0, "cannot open the file"});
    return f;
  }
  std::ostringstream s;
  s << in.rdbuf();
  return parseShtest(path, s.str());
}

std::string generateShader(const ShtestFile& file, const std::vector<size_t>& cases)
{
  std::string quoted = file.path;
  for (char& c : quoted)
    if (c == '"' || c == '\\') c = '/';
  std::string s = "#version 460\n";
  for (const std::string& e : file.extensions)
    s += e + "\n";
  s += "#include \"shtest/runtime.glsl\"\n";
  s += "#line 1 \"" + quoted + "\"\n";
  std::vector<bool> chosen(file.cases.size(), false);
  for (size_t k : cases)
    chosen.at(k) = true;
  const std::string_view body = file.body;
  size_t pos = 0;
  for (size_t k = 0; k < file.cases.size(); ++k) {
    const TestCase& tc = file.cases[k];
    if (chosen[k] || tc.end <= tc.begin) continue;
    s += body.substr(pos, tc.begin - pos);
    s.append(size_t(newlines(body.substr(tc.begin, tc.end - tc.begin))), '\n');
    pos = tc.end;
  }
  s += body.substr(pos);
  if (!s.ends_with('\n')) s += '\n';
  s += "#line 1 \"shadelab-test-main\"\n";
  s +=
    "void main()\n{\n  uint index = slPush.gridBase + gl_GlobalInvocationID.x;\n  if (index >= slPush.gridCount)\n"
    "    return;\n  slGridIndex = index;\n  switch (slPush.caseIndex) {\n";
  for (size_t k = 0; k < cases.size(); ++k)
    s += "  case " + std::to_string(k) + "u: slCase" + std::to_string(cases[k]) + "(int(index), index); break;\n";
  s += "  default: break;\n  }\n}\n";
  return s;
}

std::string generateShader(const ShtestFile& file)
{
  std::vector<size_t> all(file.cases.size());
  for (size_t k = 0; k < all.size(); ++k)
    all[k] = k;
  return generateShader(file, all);
}

}  // namespace shadelab::shtest
