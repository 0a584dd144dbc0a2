#include "brdf/compat.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <mutex>
#include <set>

#include "brdf/model.h"
#include "shader/compiler.h"
#include "shader/glsl_lexer.h"

namespace shadelab {
namespace {

// GLSL 4.60 built-in functions (chapter 8 of the specification, plus the compatibility profile's
// texture*D family, which GLSL 4.10 core code may still call). Only a filter: whether a user
// definition really collides is asked of glslang (collidesWithBuiltin).
const std::set<std::string, std::less<>>& builtinFunctions()
{
  static const std::set<std::string, std::less<>> s = {
    "radians",
    "degrees",
    "sin",
    "cos",
    "tan",
    "asin",
    "acos",
    "atan",
    "sinh",
    "cosh",
    "tanh",
    "asinh",
    "acosh",
    "atanh",
    "pow",
    "exp",
    "log",
    "exp2",
    "log2",
    "sqrt",
    "inversesqrt",
    "abs",
    "sign",
    "floor",
    "trunc",
    "round",
    "roundEven",
    "ceil",
    "fract",
    "mod",
    "modf",
    "min",
    "max",
    "clamp",
    "mix",
    "step",
    "smoothstep",
    "isnan",
    "isinf",
    "floatBitsToInt",
    "floatBitsToUint",
    "intBitsToFloat",
    "uintBitsToFloat",
    "fma",
    "frexp",
    "ldexp",
    "packUnorm2x16",
    "packSnorm2x16",
    "packUnorm4x8",
    "packSnorm4x8",
    "unpackUnorm2x16",
    "unpackSnorm2x16",
    "unpackUnorm4x8",
    "unpackSnorm4x8",
    "packHalf2x16",
    "unpackHalf2x16",
    "packDouble2x32",
    "unpackDouble2x32",
    "length",
    "distance",
    "dot",
    "cross",
    "normalize",
    "ftransform",
    "faceforward",
    "reflect",
    "refract",
    "matrixCompMult",
    "outerProduct",
    "transpose",
    "determinant",
    "inverse",
    "lessThan",
    "lessThanEqual",
    "greaterThan",
    "greaterThanEqual",
    "equal",
    "notEqual",
    "any",
    "all",
    "not",
    "uaddCarry",
    "usubBorrow",
    "umulExtended",
    "imulExtended",
    "bitfieldExtract",
    "bitfieldInsert",
    "bitfieldReverse",
    "bitCount",
    "findLSB",
    "findMSB",
    "textureSize",
    "textureQueryLod",
    "textureQueryLevels",
    "textureSamples",
    "texture",
    "textureProj",
    "textureLod",
    "textureOffset",
    "texelFetch",
    "texelFetchOffset",
    "textureProjOffset",
    "textureLodOffset",
    "textureProjLod",
    "textureProjLodOffset",
    "textureGrad",
    "textureGradOffset",
    "textureProjGrad",
    "textureProjGradOffset",
    "textureGather",
    "textureGatherOffset",
    "textureGatherOffsets",
    "texture1D",
    "texture1DProj",
    "texture1DLod",
    "texture1DProjLod",
    "texture2D",
    "texture2DProj",
    "texture2DLod",
    "texture2DProjLod",
    "texture3D",
    "texture3DProj",
    "texture3DLod",
    "texture3DProjLod",
    "textureCube",
    "textureCubeLod",
    "shadow1D",
    "shadow2D",
    "shadow1DProj",
    "shadow2DProj",
    "shadow1DLod",
    "shadow2DLod",
    "shadow1DProjLod",
    "shadow2DProjLod",
    "atomicCounterIncrement",
    "atomicCounterDecrement",
    "atomicCounter",
    "atomicCounterAdd",
    "atomicCounterSubtract",
    "atomicCounterMin",
    "atomicCounterMax",
    "atomicCounterAnd",
    "atomicCounterOr",
    "atomicCounterXor",
    "atomicCounterExchange",
    "atomicCounterCompSwap",
    "atomicAdd",
    "atomicMin",
    "atomicMax",
    "atomicAnd",
    "atomicOr",
    "atomicXor",
    "atomicExchange",
    "atomicCompSwap",
    "imageSize",
    "imageSamples",
    "imageLoad",
    "imageStore",
    "imageAtomicAdd",
    "imageAtomicMin",
    "imageAtomicMax",
    "imageAtomicAnd",
    "imageAtomicOr",
    "imageAtomicXor",
    "imageAtomicExchange",
    "imageAtomicCompSwap",
    "EmitStreamVertex",
    "EndStreamPrimitive",
    "EmitVertex",
    "EndPrimitive",
    "dFdx",
    "dFdy",
    "dFdxFine",
    "dFdyFine",
    "dFdxCoarse",
    "dFdyCoarse",
    "fwidth",
    "fwidthFine",
    "fwidthCoarse",
    "interpolateAtCentroid",
    "interpolateAtSample",
    "interpolateAtOffset",
    "noise1",
    "noise2",
    "noise3",
    "noise4",
    "barrier",
    "memoryBarrier",
    "memoryBarrierAtomicCounter",
    "memoryBarrierBuffer",
    "memoryBarrierShared",
    "memoryBarrierImage",
    "groupMemoryBarrier",
    "subpassLoad",
    "anyInvocation",
    "allInvocations",
    "allInvocationsEqual",
  };
  return s;
}

// Keywords of glslang at #version 460 for Vulkan that glslang at #version 410 for OpenGL takes as
// names (found by compiling `float WORD = 1.0;` both ways, glslang 12).
const std::set<std::string, std::less<>>& vulkanOnlyKeywords()
{
  static const std::set<std::string, std::less<>> s = [] {
    std::set<std::string, std::less<>> k = {
      "buffer",           "coherent",   "restrict",           "readonly",       "writeonly",           "atomic_uint",
      "resource",         "sampler",    "samplerShadow",      "devicecoherent", "queuefamilycoherent", "workgroupcoherent",
      "subgroupcoherent", "nonprivate", "shadercallcoherent", "pervertexNV",    "pervertexEXT",
    };
    for (const char* prefix : {"", "i", "u"}) {
      for (const char* t : {"1D", "2D", "3D", "Cube", "2DRect", "1DArray", "2DArray", "Buffer", "2DMS", "2DMSArray", "CubeArray"})
        k.insert(std::string(prefix) + "texture" + t);
      for (const char* t : {"image2DMS", "image2DMSArray", "subpassInput", "subpassInputMS"})
        k.insert(std::string(prefix) + t);
    }
    return k;
  }();
  return s;
}

const std::set<std::string, std::less<>>& glsl410Keywords()
{
  static const std::set<std::string, std::less<>> s = {
    // keywords
    "attribute",
    "const",
    "uniform",
    "varying",
    "layout",
    "centroid",
    "flat",
    "smooth",
    "noperspective",
    "patch",
    "sample",
    "break",
    "continue",
    "do",
    "for",
    "while",
    "switch",
    "case",
    "default",
    "if",
    "else",
    "subroutine",
    "in",
    "out",
    "inout",
    "float",
    "double",
    "int",
    "void",
    "bool",
    "true",
    "false",
    "invariant",
    "precise",
    "discard",
    "return",
    "uint",
    "lowp",
    "mediump",
    "highp",
    "precision",
    "struct",
    // reserved for future use
    "common",
    "partition",
    "active",
    "asm",
    "class",
    "union",
    "enum",
    "typedef",
    "template",
    "this",
    "packed",
    "goto",
    "inline",
    "noinline",
    "volatile",
    "public",
    "static",
    "extern",
    "external",
    "interface",
    "long",
    "short",
    "half",
    "fixed",
    "unsigned",
    "superp",
    "input",
    "output",
    "hvec2",
    "hvec3",
    "hvec4",
    "fvec2",
    "fvec3",
    "fvec4",
    "sampler3DRect",
    "filter",
    "sizeof",
    "cast",
    "namespace",
    "using",
    "row_major",
    "shared",
  };
  return s;
}

// The type names of GLSL 4.10: vectors, matrices, samplers and images.
bool isTypeWord(std::string_view w)
{
  static const std::set<std::string, std::less<>> s = [] {
    std::set<std::string, std::less<>> t;
    for (const char* prefix : {"", "i", "u", "b", "d"})
      for (const char* n : {"2", "3", "4"})
        t.insert(std::string(prefix) + "vec" + n);
    for (const char* prefix : {"", "d"})
      for (const char* n : {"2", "3", "4"}) {
        t.insert(std::string(prefix) + "mat" + n);
        for (const char* m : {"2", "3", "4"})
          t.insert(std::string(prefix) + "mat" + n + "x" + m);
      }
    for (const char* prefix : {"", "i", "u"}) {
      for (const char* d : {"1D", "2D", "3D", "Cube", "2DRect", "1DArray", "2DArray", "CubeArray", "Buffer", "2DMS", "2DMSArray"})
        t.insert(std::string(prefix) + "sampler" + d);
      for (const char* d : {"1D", "2D", "3D", "2DRect", "Cube", "Buffer", "1DArray", "2DArray", "CubeArray"})
        t.insert(std::string(prefix) + "image" + d);
    }
    for (const char* d : {"1D", "2D", "2DRect", "1DArray", "2DArray", "Cube", "CubeArray"})
      t.insert(std::string("sampler") + d + "Shadow");
    return t;
  }();
  return s.count(w) > 0;
}

struct Token {
  enum Kind { Ident, Other } kind = Other;
  std::string text;
  int line = 0;  // 0-based line within the shader text
};

bool identChar(char c) { return isGlslIdentifierChar(c); }

// Tokens of the code outside comments and preprocessor directives; `directiveIdents` gets the
// identifiers inside directives (a #define body is code too), `versionLines` the #version lines,
// `defines` the names of the code's own macros.
std::vector<Token> tokenize(const std::string& s, std::vector<Token>& directiveIdents, std::vector<int>& versionLines,
                            std::set<std::string>& defines)
{
  using Kind = GlslToken::Kind;
  std::vector<Token> out;
  GlslLexer lexer(s);
  for (GlslToken t; (t = lexer.nextSignificant()).kind != Kind::End;) {
    if (t.kind == Kind::Directive) {
      GlslLexer inside(t.text.substr(1), t.line);
      std::vector<std::string_view> words;
      for (GlslToken w; (w = inside.nextSignificant()).kind != Kind::End;)
        if (w.kind == Kind::Identifier) {
          directiveIdents.push_back({Token::Ident, std::string(w.text), t.line});
          words.push_back(w.text);
        }
      if (!words.empty() && words[0] == "version") versionLines.push_back(t.line);
      if (words.size() >= 2 && words[0] == "define") defines.emplace(words[1]);
      continue;
    }
    out.push_back({t.kind == Kind::Identifier ? Token::Ident : Token::Other, std::string(t.text), t.line});
  }
  return out;
}

// Whether glslang (for Vulkan) rejects `prototype` because it redeclares a built-in, asked with two
// one-line fragment shaders: the prototype as written, and with the name changed.
bool collidesWithBuiltin(const std::string& prototype, const std::string& renamedPrototype)
{
  static std::mutex mutex;
  static std::map<std::string, bool> cache;
  {
    std::lock_guard lock(mutex);
    if (const auto it = cache.find(prototype); it != cache.end()) return it->second;
  }
  auto compiles = [](const std::string& decl) {
    const std::string text = "#version 460\n" + decl + ";\nvoid main() {}\n";
    return compileGlsl(ShaderSource{"sl_compat_probe", text}, ShaderStage::Fragment).ok();
  };
  const bool collides = !compiles(prototype) && compiles(renamedPrototype);
  std::lock_guard lock(mutex);
  cache[prototype] = collides;
  return collides;
}

// GLSL built-in functions compiled as shadelab's precise versions (shaders/common/math.glsl), with
// every genType overload: llvmpipe's acos and asin are off by up to 1.6e-4 and 3.9e-4 rad, atan by
// 2e-5 relative near 0, log2 by 1.5e-7 absolute (thousands of ulp near 1), which pow multiplies by
// its exponent (docs/brdf-files.md, "Precision").
const std::map<std::string, std::string>& preciseFunctions()
{
  static const std::map<std::string, std::string> m = {{"acos", "slPreciseAcos"}, {"asin", "slPreciseAsin"},
                                                       {"atan", "slPreciseAtan"}, {"log", "slPreciseLog"},
                                                       {"log2", "slPreciseLog2"}, {"pow", "slPrecisePow"}};
  return m;
}

std::string join(const std::vector<Token>& tokens, size_t from, size_t to, const std::string& name, const std::string& as)
{
  std::string s;
  for (size_t k = from; k < to; ++k) {
    const std::string& t = tokens[k].kind == Token::Ident && tokens[k].text == name ? as : tokens[k].text;
    if (!s.empty() && tokens[k].kind == Token::Ident && identChar(s.back())) s += ' ';
    s += t;
  }
  return s;
}

// Puts slBrdfLoopGuard(K) first in the condition of every loop (the guard's ids count up from 0;
// `lines` gets each loop's line in the shader text, 0-based). The text's lines stay where they were.
std::string guardLoops(const std::string& shader, std::vector<int>& lines)
{
  using Kind = GlslToken::Kind;
  std::vector<GlslToken> tokens;
  GlslLexer lexer(shader);
  for (GlslToken t; (t = lexer.nextSignificant()).kind != Kind::End;)
    if (t.kind != Kind::Directive) tokens.push_back(t);
  std::string out;
  size_t copied = 0;
  for (size_t k = 0; k + 1 < tokens.size(); ++k) {
    const GlslToken& t = tokens[k];
    if (t.kind != Kind::Identifier || (t.text != "for" && t.text != "while") || tokens[k + 1].text != "(") continue;
    // The condition's tokens: all of while's parentheses; a for's between its two top-level ';'.
    size_t close = k + 1;
    std::vector<size_t> semicolons;
    for (int depth = 0; close < tokens.size(); ++close) {
      const std::string_view x = tokens[close].text;
      depth += (x == "(" || x == "[" || x == "{") - (x == ")" || x == "]" || x == "}");
      if (depth == 0) break;
      if (depth == 1 && x == ";") semicolons.push_back(close);
    }
    if (close >= tokens.size()) break;  // unbalanced: glslang reports it
    size_t begin = k + 1, end = close;  // the condition lies strictly between them
    if (t.text == "for") {
      if (semicolons.size() != 2) continue;
      begin = semicolons[0];
      end = semicolons[1];
    }
    const std::string guard = "slBrdfLoopGuard(" + std::to_string(lines.size()) + "u)";
    lines.push_back(t.line);
    const size_t condBegin = tokens[begin].offset + 1, condEnd = tokens[end].offset;
    out.append(shader, copied, condBegin - copied);
    if (end == begin + 1) {
      out += " " + guard + " ";
    } else {
      out += " " + guard + " && (";
      out.append(shader, condBegin, condEnd - condBegin);
      out += ")";
    }
    copied = condEnd;
  }
  out.append(shader, copied);
  return out;
}

}  // namespace

bool isGlsl410Keyword(std::string_view word) { return glsl410Keywords().count(word) > 0 || isTypeWord(word); }
bool isVulkanOnlyKeyword(std::string_view word) { return vulkanOnlyKeywords().count(word) > 0; }
bool isGlslBuiltinFunction(std::string_view word) { return builtinFunctions().count(word) > 0; }

BrdfCompat brdfCompat(const BrdfModel& model)
{
  BrdfCompat c;
  c.shader = model.shader;
  std::vector<Token> directiveIdents;
  std::vector<int> versionLines;
  std::set<std::string> userMacros;  // `#define pow(a, b) ...`: the model's own, like its functions
  const std::vector<Token> tokens = tokenize(model.shader, directiveIdents, versionLines, userMacros);
  std::map<std::string, std::string> renames;  // name -> why
  auto where = [&](int shaderLine) { return model.file + ":" + std::to_string(model.shaderLine + shaderLine); };

  // Parameters: plain globals, so they must not be keywords here or hide a built-in from the code
  // that follows (BRDF Explorer declared them as uniforms before the user's code, so the user's
  // code cannot have called a built-in of that name either).
  for (const BrdfParam& p : model.params) {
    if (isVulkanOnlyKeyword(p.name))
      renames.emplace(p.name, model.file + ":" + std::to_string(p.line) + ": parameter '" + p.name +
                                "' is a keyword of GLSL 4.60 for Vulkan; compiled as sl_user_" + p.name);
    else if (isGlslBuiltinFunction(p.name))
      renames.emplace(p.name, model.file + ":" + std::to_string(p.line) + ": parameter '" + p.name +
                                "' hides the GLSL built-in function " + p.name + "(); compiled as sl_user_" + p.name);
  }

  // Names that are keywords only in GLSL 4.60 / Vulkan GLSL, wherever they occur.
  for (const std::vector<Token>* list : {&tokens, static_cast<const std::vector<Token>*>(&directiveIdents)})
    for (const Token& t : *list)
      if (t.kind == Token::Ident && isVulkanOnlyKeyword(t.text))
        renames.emplace(t.text,
                        where(t.line) + ": '" + t.text + "' is a keyword of GLSL 4.60 for Vulkan; compiled as sl_user_" + t.text);

  // Declarations at file scope: functions that redeclare a built-in, variables named like one.
  int depth = 0;
  for (size_t k = 0; k < tokens.size(); ++k) {
    const Token& t = tokens[k];
    if (t.kind == Token::Other) {
      depth += t.text == "{" ? 1 : t.text == "}" ? -1 : 0;
      depth = std::max(depth, 0);
      continue;
    }
    if (depth != 0 || k == 0 || !isGlslBuiltinFunction(t.text)) continue;
    const Token& prev = tokens[k - 1];
    const bool afterType = prev.kind == Token::Ident || prev.text == "]";
    if (!afterType || k + 1 >= tokens.size()) continue;
    const std::string& next = tokens[k + 1].text;
    if (next == "(") {
      size_t close = k + 1;
      for (int paren = 0; close < tokens.size(); ++close) {
        paren += tokens[close].text == "(" ? 1 : tokens[close].text == ")" ? -1 : 0;
        if (paren == 0) break;
      }
      if (close + 1 >= tokens.size() || (tokens[close + 1].text != "{" && tokens[close + 1].text != ";")) continue;
      // The return type: the identifiers (type and qualifiers) and array brackets before the name.
      size_t begin = k;
      while (begin > 0 &&
             (tokens[begin - 1].kind == Token::Ident || tokens[begin - 1].text == "[" || tokens[begin - 1].text == "]" ||
              (tokens[begin - 1].kind == Token::Other && std::isdigit(static_cast<unsigned char>(tokens[begin - 1].text[0])))))
        --begin;
      const std::string proto = join(tokens, begin, close + 1, "", "");
      const std::string renamed = join(tokens, begin, close + 1, t.text, "sl_probe_" + t.text);
      if (!renames.count(t.text) && collidesWithBuiltin(proto, renamed))
        renames.emplace(t.text, where(t.line) + ": '" + proto +
                                  "' redeclares a GLSL built-in, which glslang for Vulkan rejects; "
                                  "compiled as sl_user_" +
                                  t.text + " (the user's definition hides the built-in, as in OpenGL)");
    } else if (next == "=" || next == ";" || next == "," || next == "[") {
      renames.emplace(t.text, where(t.line) + ": the global '" + t.text + "' hides the GLSL built-in function " + t.text +
                                "(); compiled as sl_user_" + t.text);
    }
  }

  for (const auto& [name, why] : renames) {
    c.renamed.push_back(name);
    c.notes.push_back(why);
  }

  // Built-in functions whose precision on the device shadelab does not take as given: the code's
  // calls become calls of shadelab's precise versions (shaders/common/math.glsl), unless the model
  // declares the name itself. The first use gives the note its line.
  // A macro of the model's own of that name (`#define pow(a, b) ...`) is the model's, too.
  std::map<std::string, int> preciseUses;  // name -> first line
  for (const std::vector<Token>* list : {&tokens, static_cast<const std::vector<Token>*>(&directiveIdents)})
    for (const Token& t : *list)
      if (t.kind == Token::Ident && !renames.count(t.text) && !userMacros.count(t.text) && preciseFunctions().count(t.text)) {
        const auto it = preciseUses.emplace(t.text, t.line).first;
        it->second = std::min(it->second, t.line);
      }
  for (const auto& [name, line] : preciseUses) {
    c.precise.push_back(name);
    c.notes.push_back(where(line) + ": " + name + "() compiled as " + preciseFunctions().at(name) +
                      "() (shadelab's precise version; docs/brdf-files.md, \"Precision\")");
  }

  // #version lines: blanked (the line stays, so later lines keep their numbers).
  if (!versionLines.empty()) {
    std::vector<std::string> lines;
    size_t start = 0;
    for (size_t e; (e = c.shader.find('\n', start)) != std::string::npos; start = e + 1)
      lines.push_back(c.shader.substr(start, e - start));
    const std::string rest = c.shader.substr(start);
    for (int l : versionLines) {
      if (size_t(l) < lines.size()) {
        c.notes.push_back(where(l) + ": '" + lines[size_t(l)] + "' ignored (shadelab compiles GLSL 4.60 for Vulkan)");
        lines[size_t(l)].clear();
      }
    }
    c.shader.clear();
    for (const std::string& l : lines)
      c.shader += l + "\n";
    c.shader += rest;
  }
  c.shader = guardLoops(c.shader, c.loopLines);
  for (int& line : c.loopLines)
    line += model.shaderLine;
  return c;
}

std::string BrdfCompat::compiledName(const std::string& name) const
{
  return std::binary_search(renamed.begin(), renamed.end(), name) ? "sl_user_" + name : name;
}

std::string BrdfCompat::prologue(bool preciseMath) const
{
  std::string s;
  for (const std::string& name : renamed)
    s += "#define " + name + " sl_user_" + name + "\n";
  if (preciseMath && !precise.empty()) {
    s += "#include \"common/math.glsl\"\n";
    for (const std::string& name : precise)
      s += "#define " + name + " " + preciseFunctions().at(name) + "\n";
  }
  return s;
}

std::string BrdfCompat::epilogue(bool preciseMath) const
{
  std::string s;
  for (const std::string& name : renamed)
    s += "#undef " + name + "\n";
  if (preciseMath)
    for (const std::string& name : precise)
      s += "#undef " + name + "\n";
  return s;
}

}  // namespace shadelab
