#include "brdf/model.h"
#include "brdf/compat.h"
#include "brdf/merl.h"
#include "brdf/model_glsl.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <sstream>

#include "common/shared_layout.h"
#include "error.h"
#include "shader/embedded.h"
#include "shader/glsl_lexer.h"

namespace shadelab {
namespace {

std::vector<std::string> splitWords(std::string_view s)
{
  std::vector<std::string> words;
  std::istringstream in{std::string(s)};
  for (std::string w; in >> w;)
    words.push_back(w);
  return words;
}

std::string trim(std::string_view s)
{
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

std::optional<float> parseFloat(const std::string& s)
{
  float v = 0.0f;
  const char* end = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(s.data(), end, v);
  if (ec != std::errc() || ptr != end || !std::isfinite(v)) return std::nullopt;
  return v;
}

// Why parseFloat refused `s`: a number beyond float's range, one that is not finite, or no number.
std::string notAFloat(const std::string& s)
{
  double d = 0.0;
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data(), end, d);
  if (ptr == end && (ec == std::errc::result_out_of_range || (ec == std::errc() && std::isfinite(d))))
    return "'" + s + "' is beyond a float's range (magnitudes up to 3.4e38)";
  if (ptr == end && ec == std::errc()) return "'" + s + "' is not finite";
  return "'" + s + "' is not a number";
}

bool isIdentifier(std::string_view s)
{
  return !s.empty() && isGlslIdentifierStart(s[0]) && std::all_of(s.begin(), s.end(), isGlslIdentifierChar) &&
         !s.starts_with("gl_");
}

// glslang's limit on the length of a name.
constexpr size_t kMaxNameLength = 1024;

// "{tag}" at the end of a parameter line's comment: where the '{' is and the tag, or npos.
std::pair<size_t, std::string> trailingTag(const std::string& comment)
{
  const size_t close = comment.find_last_not_of(" \t\r\f\v\n");
  if (close == std::string::npos || comment[close] != '}') return {std::string::npos, ""};
  const size_t open = comment.rfind('{', close);
  if (open == std::string::npos || open + 1 == close) return {std::string::npos, ""};
  const std::string tag = comment.substr(open + 1, close - open - 1);
  const bool valid =
    std::all_of(tag.begin(), tag.end(), [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'; });
  return valid ? std::pair{open, tag} : std::pair{std::string::npos, std::string()};
}

[[noreturn]] void fail(const std::string& file, int line, const std::string& what)
{
  throw Error(file + ":" + std::to_string(line) + ": " + what);
}

BrdfParam parseParamLine(const std::string& file, int lineNo, const std::string& line)
{
  BrdfParam p;
  p.line = lineNo;
  std::string body = line;
  if (const auto hash = line.find('#'); hash != std::string::npos) {
    body = line.substr(0, hash);
    std::string comment = trim(line.substr(hash + 1));
    if (const auto [at, tag] = trailingTag(comment); at != std::string::npos) {
      p.map = tag;
      if (mapTagId(p.map) == 0) fail(file, lineNo, "unknown material tag {" + p.map + "} (docs/brdfs.md lists them)");
      comment = trim(comment.substr(0, at));
    }
    p.description = comment;
  }
  const auto w = splitWords(body);
  const std::string usage = "expected 'float NAME MIN MAX DEFAULT', 'bool NAME 0|1' or 'color NAME R G B'";
  for (const std::string& word : w)
    if (word.starts_with('{'))
      fail(file, lineNo,
           "'" + word +
             "': a material tag goes at the end of the line's comment, after '#' (float NAME MIN MAX DEFAULT "
             "# description {tag})");
  if (w.empty()) fail(file, lineNo, usage);
  auto number = [&](size_t i, const char* what) {
    const auto v = parseFloat(w[i]);
    if (!v) fail(file, lineNo, std::string(what) + " of parameter '" + w[1] + "': " + notAFloat(w[i]));
    return *v;
  };
  if (w.size() >= 2 && w[1].size() > kMaxNameLength)
    fail(file, lineNo,
         "a parameter name of " + std::to_string(w[1].size()) + " characters; GLSL allows at most " +
           std::to_string(kMaxNameLength));
  if (w.size() >= 2 && !isIdentifier(w[1])) fail(file, lineNo, "'" + w[1] + "' is not a valid parameter name");
  if (w.size() >= 2 && (isGlsl410Keyword(w[1]) || w[1] == "BRDF" || w[1].find("__") != std::string::npos))
    fail(file, lineNo, "'" + w[1] + "' cannot name a parameter (a GLSL keyword or reserved name)");
  if (w[0] == "float") {
    if (w.size() != 5) fail(file, lineNo, "a float parameter takes NAME MIN MAX DEFAULT; " + usage);
    p.type = ParamType::Float;
    p.name = w[1];
    p.min = number(2, "the minimum");
    p.max = number(3, "the maximum");
    p.defaultValue = glm::vec3(number(4, "the default"), 0.0f, 0.0f);
    if (p.min > p.max) fail(file, lineNo, "parameter '" + p.name + "': minimum " + w[2] + " is above maximum " + w[3]);
    if (p.defaultValue.x < p.min || p.defaultValue.x > p.max)
      fail(file, lineNo, "parameter '" + p.name + "': default " + w[4] + " is outside [" + w[2] + ", " + w[3] + "]");
  } else if (w[0] == "bool") {
    if (w.size() != 3 || (w[2] != "0" && w[2] != "1")) fail(file, lineNo, "a bool parameter takes NAME 0|1; " + usage);
    p.type = ParamType::Bool;
    p.name = w[1];
    p.defaultValue = glm::vec3(w[2] == "1" ? 1.0f : 0.0f, 0.0f, 0.0f);
  } else if (w[0] == "color") {
    if (w.size() != 5) fail(file, lineNo, "a color parameter takes NAME R G B; " + usage);
    p.type = ParamType::Color;
    p.name = w[1];
    p.defaultValue = glm::vec3(number(2, "red"), number(3, "green"), number(4, "blue"));
    p.max = std::numeric_limits<float>::max();
  } else {
    fail(file, lineNo, "unknown parameter type '" + w[0] + "'; " + usage);
  }
  return p;
}

}  // namespace

int BrdfModel::find(std::string_view paramName) const
{
  for (size_t i = 0; i < params.size(); ++i)
    if (params[i].name == paramName) return int(i);
  return -1;
}

std::string toString(ParamType type)
{
  switch (type) {
    case ParamType::Float: return "float";
    case ParamType::Bool: return "bool";
    case ParamType::Color: return "color";
  }
  return "?";
}

BrdfModel parseBrdf(std::string_view text, const std::string& file, const std::string& name)
{
  BrdfModel model;
  model.name = name;
  model.file = file;
  std::vector<std::string> lines;
  {
    std::string line;
    if (text.starts_with("\xEF\xBB\xBF"))  // a UTF-8 byte order mark
      text.remove_prefix(3);
    std::istringstream in{std::string(text)};
    while (std::getline(in, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      lines.push_back(line);
    }
  }
  enum class Section { None, Parameters, Shader, Skipped } section = Section::None;
  std::string sectionName;
  int sectionLine = 0;
  bool sawType = false, sawShader = false;
  std::string shader;
  for (size_t i = 0; i < lines.size(); ++i) {
    const int lineNo = int(i) + 1;
    const std::string t = trim(lines[i]);
    if (section == Section::Shader || section == Section::Skipped) {
      if (t.rfind("::end", 0) == 0) {
        const auto w = splitWords(t);
        if (w.size() != 2 || w[1] != sectionName)
          fail(file, lineNo,
               "expected '::end " + sectionName + "' to close the section opened at line " + std::to_string(sectionLine));
        section = Section::None;
      } else if (section == Section::Shader) {
        shader += lines[i] + "\n";
      }
      continue;
    }
    if (t.empty()) continue;
    if (t[0] == '#') {
      if (sawType && model.summary.empty() && section == Section::None) model.summary = trim(t.substr(1));
      continue;
    }
    if (!sawType) {
      if (t != "analytic")
        fail(file, lineNo, "expected the type line 'analytic', found '" + t + "' (only analytic BRDFs are supported)");
      sawType = true;
      continue;
    }
    if (t.rfind("::begin", 0) == 0) {
      if (section != Section::None)
        fail(file, lineNo, "'::begin' inside the section '" + sectionName + "' opened at line " + std::to_string(sectionLine));
      const auto w = splitWords(t);
      if (w.size() != 2) fail(file, lineNo, "expected '::begin SECTION'");
      sectionName = w[1];
      sectionLine = lineNo;
      if (sectionName == "parameters") {
        section = Section::Parameters;
      } else if (sectionName == "shader") {
        if (sawShader) fail(file, lineNo, "a second shader section");
        sawShader = true;
        section = Section::Shader;
        model.shaderLine = lineNo + 1;
      } else if (sectionName == "isFunc") {
        section = Section::Skipped;
        model.notes.push_back(file + ":" + std::to_string(lineNo) + ": section '" + sectionName +
                              "' skipped (not used by shadelab)");
      } else {
        fail(file, lineNo, "unknown section '" + sectionName + "' (known: parameters, shader, isFunc)");
      }
      continue;
    }
    if (t.rfind("::end", 0) == 0) {
      const auto w = splitWords(t);
      if (section == Section::None || w.size() != 2 || w[1] != sectionName)
        fail(file, lineNo, "'" + t + "' closes no open section");
      section = Section::None;
      continue;
    }
    if (section == Section::Parameters) {
      BrdfParam p = parseParamLine(file, lineNo, t);
      if (const int prev = model.find(p.name); prev >= 0)
        fail(file, lineNo,
             "duplicate parameter '" + p.name + "' (first declared at line " + std::to_string(model.params[size_t(prev)].line) +
               ")");
      // Each parameter has four specialisation constant ids (common/shared_layout.h).
      if (model.params.size() == SL_MAX_PARAMS) fail(file, lineNo, "more than " + std::to_string(SL_MAX_PARAMS) + " parameters");
      model.params.push_back(std::move(p));
      continue;
    }
    fail(file, lineNo, "unexpected text outside a section: '" + t + "'");
  }
  if (!sawType) fail(file, 1, "empty file: expected the type line 'analytic'");
  if (section != Section::None)
    fail(file, sectionLine, "section '" + sectionName + "' is never closed with '::end " + sectionName + "'");
  if (!sawShader) fail(file, int(lines.size()), "no '::begin shader' section");
  model.shader = shader;

  // The entry point: exactly vec3 BRDF(vec3, vec3, vec3, vec3, vec3), searched in the code's tokens
  // (comments and spaces left out); parameters may be `in` and `const`, and a prototype before the
  // definition is fine.
  std::vector<GlslToken> tokens;
  GlslLexer lexer(model.shader, model.shaderLine);
  for (GlslToken t; (t = lexer.nextSignificant()).kind != GlslToken::Kind::End;)
    tokens.push_back(t);
  auto is = [&](size_t k, std::string_view word) { return k < tokens.size() && tokens[k].text == word; };
  auto isName = [&](size_t k) { return k < tokens.size() && tokens[k].kind == GlslToken::Kind::Identifier; };
  // The definition's parameter names, and the tokens it spans, when `vec3 BRDF(` at k begins one.
  auto definitionAt = [&](size_t k, size_t& end) {
    std::vector<std::string_view> names;
    if (!is(k, "vec3") || !is(k + 1, "BRDF") || !is(k + 2, "(")) return names;
    size_t i = k + 3;
    for (int param = 0; param < 5; ++param) {
      if (param > 0 && !is(i++, ",")) return std::vector<std::string_view>{};
      while (is(i, "const") || is(i, "in") || is(i, "highp") || is(i, "mediump"))
        ++i;
      if (!is(i, "vec3") || !isName(i + 1)) return std::vector<std::string_view>{};
      names.push_back(tokens[i + 1].text);
      i += 2;
    }
    if (!is(i, ")") || !is(i + 1, "{")) return std::vector<std::string_view>{};
    end = i + 2;
    return names;
  };
  size_t begin = 0, end = 0;
  std::vector<std::string_view> names;
  for (; begin < tokens.size() && names.empty(); ++begin)
    names = definitionAt(begin, end);
  if (names.empty()) {
    for (size_t k = 0; k + 1 < tokens.size(); ++k)
      if (is(k, "BRDF") && is(k + 1, "("))
        fail(file, tokens[k].line, "BRDF has the wrong signature; expected 'vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)'");
    fail(file, model.shaderLine, "the shader defines no function 'vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)'");
  }
  --begin;
  // Whether the code names the definition's X or Y anywhere outside its parameter list (in a
  // directive too: a macro may read them).
  model.readsTangentFrame = false;
  auto namesXOrY = [&](std::string_view word) { return word == names[3] || word == names[4]; };
  for (size_t k = 0; k < tokens.size() && !model.readsTangentFrame; ++k) {
    if (k >= begin && k < end) continue;
    if (tokens[k].kind == GlslToken::Kind::Directive) {
      GlslLexer inside(tokens[k].text.substr(1));
      for (GlslToken t; (t = inside.nextSignificant()).kind != GlslToken::Kind::End;)
        model.readsTangentFrame |= t.kind == GlslToken::Kind::Identifier && namesXOrY(t.text);
    } else {
      model.readsTangentFrame |= tokens[k].kind == GlslToken::Kind::Identifier && namesXOrY(tokens[k].text);
    }
  }
  return model;
}

BrdfModel loadBrdfFile(const std::filesystem::path& path)
{
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  if (!in || std::filesystem::is_directory(path, ec)) throw Error(path.string() + ": cannot read the BRDF file");
  std::ostringstream s;
  s << in.rdbuf();
  return parseBrdf(s.str(), path.string(), path.stem().string());
}

const std::vector<BrdfModel>& builtinModels()
{
  static const std::vector<BrdfModel> models = [] {
    std::vector<BrdfModel> all;
    for (const EmbeddedFile& f : embeddedFiles()) {
      const std::filesystem::path p(f.path);
      if (p.parent_path() == "brdf" && p.extension() == ".brdf") {
        all.push_back(parseBrdf(f.text, std::string(f.path), p.stem().string()));
        all.back().builtin = true;
      }
    }
    std::sort(all.begin(), all.end(), [](const BrdfModel& a, const BrdfModel& b) { return a.name < b.name; });
    return all;
  }();
  return models;
}

BrdfModel resolveModel(const std::string& spec)
{
  for (const BrdfModel& m : builtinModels())
    if (m.name == spec) return m;
  std::error_code ec;
  if (spec.ends_with(".binary")) {
    if (!std::filesystem::exists(spec, ec)) throw Error(spec + ": no such MERL file");
    return loadMerlFile(spec);
  }
  if (spec.ends_with(".brdf") || std::filesystem::is_regular_file(spec, ec)) {
    if (!std::filesystem::exists(spec, ec)) throw Error(spec + ": no such BRDF file");
    return loadBrdfFile(spec);
  }
  std::string known;
  for (const BrdfModel& m : builtinModels())
    known += (known.empty() ? "" : ", ") + m.name;
  throw UsageError("unknown BRDF '" + spec + "'; known models: " + known + " (or a path to a .brdf or MERL .binary file)");
}

ParamValues defaultValues(const BrdfModel& model)
{
  ParamValues v;
  for (const BrdfParam& p : model.params)
    v.push_back(glm::vec4(p.defaultValue, 0.0f));
  return v;
}

void setParam(const BrdfModel& model, ParamValues& values, const std::string& name, const std::string& text)
{
  const int i = model.find(name);
  if (i < 0) {
    std::string known;
    for (const BrdfParam& p : model.params)
      known += (known.empty() ? "" : ", ") + p.name;
    throw UsageError("--param " + name + ": model '" + model.name + "' has no parameter '" + name + "'" +
                     (known.empty() ? std::string(" (it has none)") : "; its parameters: " + known));
  }
  const BrdfParam& p = model.params[size_t(i)];
  auto number = [&](const std::string& s) {
    const auto v = parseFloat(trim(s));
    if (!v) throw UsageError("--param " + name + "=" + text + ": " + notAFloat(trim(s)));
    return *v;
  };
  glm::vec3 v(0.0f);
  switch (p.type) {
    case ParamType::Float:
      v.x = number(text);
      if (v.x < p.min || v.x > p.max)
        throw UsageError("--param " + name + "=" + text + ": outside the range [" + std::to_string(p.min) + ", " +
                         std::to_string(p.max) + "]");
      break;
    case ParamType::Bool:
      if (text == "1" || text == "true" || text == "on")
        v.x = 1.0f;
      else if (text == "0" || text == "false" || text == "off")
        v.x = 0.0f;
      else
        throw UsageError("--param " + name + "=" + text + ": a bool takes 0, 1, true or false");
      break;
    case ParamType::Color: {
      std::vector<std::string> parts;
      std::stringstream in(text);
      for (std::string part; std::getline(in, part, ',');)
        parts.push_back(part);
      if (parts.size() == 1)
        v = glm::vec3(number(parts[0]));
      else if (parts.size() == 3)
        v = glm::vec3(number(parts[0]), number(parts[1]), number(parts[2]));
      else
        throw UsageError("--param " + name + "=" + text + ": a color takes R,G,B or one number");
      if (v.x < 0.0f || v.y < 0.0f || v.z < 0.0f)
        throw UsageError("--param " + name + "=" + text + ": a color cannot be negative");
      break;
    }
  }
  values[size_t(i)] = glm::vec4(v, 0.0f);
}

void applyParamAssignment(const BrdfModel& model, ParamValues& values, const std::string& assignment)
{
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw UsageError("--param " + assignment + ": expected NAME=VALUE");
  setParam(model, values, assignment.substr(0, eq), assignment.substr(eq + 1));
}

}  // namespace shadelab
