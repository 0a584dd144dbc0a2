#include "shader/compiler.h"

#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>

#include <unistd.h>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/build_info.h>
#include <glslang/SPIRV/GlslangToSpv.h>
#include <spirv-tools/libspirv.hpp>

#include "error.h"
#include "image/atomic_file.h"
#include "shader/embedded.h"

namespace shadelab {
namespace {

namespace fs = std::filesystem;

std::optional<std::string> readFile(const fs::path& p)
{
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return std::nullopt;
  std::ifstream in(p, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Resolves #include: the includer's folder, then the user's folders, then the embedded tree.
class Includer final : public glslang::TShader::Includer {
public:
  Includer(const CompileOptions& options, bool rootIsEmbedded, std::string rootName)
      : dirs_(options.includeDirs), virtualFiles_(options.virtualFiles)
  {
    if (rootIsEmbedded) embeddedNames_.insert(rootName);
  }

  IncludeResult* includeLocal(const char* header, const char* includer, size_t) override
  {
    return resolve(header, includer, true);
  }
  IncludeResult* includeSystem(const char* header, const char* includer, size_t) override
  {
    return resolve(header, includer, false);
  }
  void releaseInclude(IncludeResult* r) override
  {
    if (r) {
      delete static_cast<std::string*>(r->userData);
      delete r;
    }
  }

private:
  IncludeResult* found(std::string name, std::string text)
  {
    auto* owned = new std::string(std::move(text));
    return new IncludeResult(std::move(name), owned->data(), owned->size(), owned);
  }

  IncludeResult* resolve(const char* header, const char* includer, bool local)
  {
    const fs::path h(header);
    const std::string includerName = includer ? includer : "";
    const bool includerEmbedded = embeddedNames_.count(includerName) > 0;
    for (const auto& [name, text] : virtualFiles_) {
      if (name == header) {
        embeddedNames_.insert(name);
        return found(name, text);
      }
    }
    if (local && !includerName.empty() && !includerEmbedded) {
      const fs::path p = fs::path(includerName).parent_path() / h;
      if (auto text = readFile(p)) return found(p.lexically_normal().string(), std::move(*text));
    }
    for (const fs::path& dir : dirs_) {
      if (auto text = readFile(dir / h)) return found((dir / h).lexically_normal().string(), std::move(*text));
    }
    std::vector<std::string> candidates;
    if (local && includerEmbedded)
      candidates.push_back((fs::path(includerName).parent_path() / h).lexically_normal().generic_string());
    candidates.push_back(h.lexically_normal().generic_string());
    for (const std::string& c : candidates) {
      if (auto text = findEmbedded(c)) {
        embeddedNames_.insert(c);
        return found(c, std::string(*text));
      }
    }
    return nullptr;  // glslang reports it at the including file's line
  }

  const std::vector<fs::path>& dirs_;
  const std::vector<std::pair<std::string, std::string>>& virtualFiles_;
  std::set<std::string> embeddedNames_;
};

EShLanguage toGlslang(ShaderStage s)
{
  switch (s) {
    case ShaderStage::Vertex: return EShLangVertex;
    case ShaderStage::Fragment: return EShLangFragment;
    case ShaderStage::Compute: return EShLangCompute;
  }
  return EShLangCompute;
}

// glslang logs "ERROR: name:line: text"; keep the name and line, drop the summary lines.
void parseLog(const std::string& log, const std::string& fallbackName, std::vector<CompileMessage>& out)
{
  static const std::regex located(R"(^(ERROR|WARNING): (.+?):(\d+): (.*)$)");
  std::istringstream in(log);
  std::string line;
  std::smatch m;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (std::regex_match(line, m, located)) {
      out.push_back({m[2].str(), std::stoi(m[3].str()), m[4].str(), m[1].str() == "ERROR"});
    } else if (line.rfind("ERROR: ", 0) == 0) {
      if (line.find("compilation errors") != std::string::npos || line.find("No code generated") != std::string::npos) continue;
      out.push_back({fallbackName, 0, line.substr(7), true});
    }
  }
}

// SPIR-V cache: glslang takes about a quarter of a second for the raster stages, every run, for
// the same few variants. Keyed by everything that decides the output; off with
// SHADELAB_SHADER_CACHE=0, elsewhere with SHADELAB_SHADER_CACHE=DIR.
std::optional<fs::path> cacheDir()
{
  if (const char* env = std::getenv("SHADELAB_SHADER_CACHE"); env && *env)
    return std::string(env) == "0" ? std::nullopt : std::optional<fs::path>(env);
  // The XDG spec has relative values ignored: they would put the cache under whatever folder the
  // command runs in.
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg == '/') return fs::path(xdg) / "shadelab" / "spirv";
  if (const char* home = std::getenv("HOME"); home && *home == '/') return fs::path(home) / ".cache" / "shadelab" / "spirv";
  return std::nullopt;
}

struct Fnv {
  uint64_t h = 1469598103934665603ull;
  void add(std::string_view s)
  {
    for (unsigned char c : s)
      h = (h ^ c) * 1099511628211ull;
    h = (h ^ 0xff) * 1099511628211ull;  // separator, so "ab"+"c" differs from "a"+"bc"
  }
};

// The embedded tree, or with SHADELAB_SHADER_DIR=DIR (development: edit shaders without a rebuild)
// the same paths read from DIR where a file exists there.
const std::vector<EmbeddedFile>& shaderTree()
{
  static const std::vector<EmbeddedFile> tree = [] {
    const char* dir = std::getenv("SHADELAB_SHADER_DIR");
    if (!dir || !*dir) return embeddedFiles();
    static std::deque<std::string> texts;
    std::vector<EmbeddedFile> files;
    for (const EmbeddedFile& e : embeddedFiles()) {
      std::ifstream in(fs::path(dir) / e.path, std::ios::binary);
      if (!in) {
        files.push_back(e);
        continue;
      }
      texts.emplace_back((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      files.push_back({e.path, texts.back()});
    }
    return files;
  }();
  return tree;
}

uint64_t embeddedHash()
{
  static const uint64_t hash = [] {
    Fnv f;
    for (const EmbeddedFile& e : shaderTree()) {
      f.add(e.path);
      f.add(e.text);
    }
    return f.h;
  }();
  return hash;
}

// A cache entry: this header, then the SPIR-V words. The key repeats the file name's hash (a file
// copied under another name is not used) and the content hash catches a damaged or cut-off file.
struct CacheHeader {
  char magic[8] = {'S', 'L', 'S', 'P', 'V', 'C', '0', '2'};
  uint64_t key = 0;
  uint64_t contentHash = 0;
  uint64_t words = 0;
};

uint64_t contentHash(const std::vector<uint32_t>& spirv)
{
  Fnv f;
  f.add(std::string_view(reinterpret_cast<const char*>(spirv.data()), spirv.size() * 4));
  return f.h;
}

struct CacheEntry {
  fs::path path;
  uint64_t key = 0;
};

std::optional<CacheEntry> cacheEntry(const ShaderSource& source, ShaderStage stage, const CompileOptions& options)
{
  if (!options.includeDirs.empty()) return std::nullopt;  // user include files are not part of the key
  const auto dir = cacheDir();
  if (!dir) return std::nullopt;
  Fnv f;
  f.add(std::to_string(int(stage)));
  f.add(source.name);
  f.add(source.text);
  for (const auto& [k, v] : options.defines) {
    f.add(k);
    f.add(v);
  }
  for (const auto& [k, v] : options.virtualFiles) {
    f.add(k);
    f.add(v);
  }
  f.add(std::to_string(embeddedHash()));
  f.add(std::to_string(GLSLANG_VERSION_MAJOR * 1000 + GLSLANG_VERSION_MINOR));
  // The entry's format: another name for each, so builds of another format never read these.
  f.add(std::string_view(CacheHeader{}.magic, sizeof(CacheHeader::magic)));
  char name[32];
  std::snprintf(name, sizeof(name), "%016llx.spv", static_cast<unsigned long long>(f.h));
  return CacheEntry{*dir / name, f.h};
}

// The entry's SPIR-V; empty when there is none. A damaged entry (wrong key, size or content hash,
// or SPIR-V the validator refuses) is reported in one line and compiled again, never used.
std::vector<uint32_t> readCached(const CacheEntry& entry)
{
  std::ifstream in(entry.path, std::ios::binary);
  if (!in) return {};
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const CacheHeader expected;
  CacheHeader h;
  const char* problem = nullptr;
  std::vector<uint32_t> words;
  if (bytes.size() < sizeof h || std::memcmp(bytes.data(), expected.magic, sizeof h.magic) != 0) {
    problem = "not a shadelab cache entry";
  } else {
    std::memcpy(&h, bytes.data(), sizeof h);
    if (h.key != entry.key)
      problem = "its key does not match its name";
    else if (bytes.size() - sizeof h != h.words * 4 || h.words < 5)
      problem = "its size is wrong";
    else {
      words.resize(h.words);
      std::memcpy(words.data(), bytes.data() + sizeof h, bytes.size() - sizeof h);
      if (contentHash(words) != h.contentHash)
        problem = "its content hash does not match";
      else if (!validateSpirv(words).empty())
        problem = "the SPIR-V validator refuses it";
    }
  }
  if (!problem) return words;
  std::fprintf(stderr, "shadelab: note: the shader cache entry %s is damaged (%s); compiling the shader again\n",
               entry.path.c_str(), problem);
  return {};
}

void writeCached(const CacheEntry& entry, const std::vector<uint32_t>& spirv)
{
  std::error_code ec;
  fs::create_directories(entry.path.parent_path(), ec);
  CacheHeader h;
  h.key = entry.key;
  h.contentHash = contentHash(spirv);
  h.words = spirv.size();
  try {
    // Unnamed until complete: a full disk or a killed process leaves no partial entry behind.
    OutputWriter out(entry.path);
    out.write(&h, sizeof h);
    out.write(spirv.data(), spirv.size() * 4);
    out.commit();
  } catch (const Error&) {
    // A cache that cannot be written only costs the next run a compile.
  }
}

}  // namespace

std::optional<std::string_view> findEmbedded(std::string_view path)
{
  for (const EmbeddedFile& f : shaderTree())
    if (f.path == path) return f.text;
  return std::nullopt;
}

std::string CompileMessage::toString() const
{
  return file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + (error ? "error: " : "warning: ") + text;
}

std::string CompileResult::errorText() const
{
  std::string s;
  for (const CompileMessage& m : messages)
    s += m.toString() + "\n";
  return s;
}

CompileResult compileGlsl(const ShaderSource& source, ShaderStage stage, const CompileOptions& options)
{
  const auto cached = cacheEntry(source, stage, options);
  if (cached) {
    CompileResult hit;
    hit.spirv = readCached(*cached);
    if (!hit.spirv.empty()) return hit;
  }
  CompileResult result = compileWithGlslang(source, stage, options);
  if (cached && result.ok()) writeCached(*cached, result.spirv);
  return result;
}

CompileResult compileWithGlslang(const ShaderSource& source, ShaderStage stage, const CompileOptions& options)
{
  static std::once_flag once;
  std::call_once(once, [] { glslang::InitializeProcess(); });

  CompileResult result;
  const EShLanguage lang = toGlslang(stage);
  glslang::TShader shader(lang);
  const char* text = source.text.c_str();
  const int length = int(source.text.size());
  const char* name = source.name.c_str();
  shader.setStringsWithLengthsAndNames(&text, &length, &name, 1);

  std::string preamble = "#extension GL_GOOGLE_include_directive : require\n";
  for (const auto& [key, value] : options.defines)
    preamble += "#define " + key + " " + value + "\n";
  shader.setPreamble(preamble.c_str());
  shader.setEnvInput(glslang::EShSourceGlsl, lang, glslang::EShClientVulkan, 100);
  shader.setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_3);
  shader.setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_6);

  const bool embedded = findEmbedded(source.name).has_value();
  Includer includer(options, embedded, source.name);
  const auto messages = EShMessages(EShMsgSpvRules | EShMsgVulkanRules);
  if (!shader.parse(GetDefaultResources(), 460, ECoreProfile, false, false, messages, includer)) {
    parseLog(shader.getInfoLog(), source.name, result.messages);
    if (result.messages.empty()) result.messages.push_back({source.name, 0, "glslang failed to parse the shader", true});
    return result;
  }
  parseLog(shader.getInfoLog(), source.name, result.messages);  // warnings

  glslang::TProgram program;
  program.addShader(&shader);
  if (!program.link(messages)) {
    parseLog(program.getInfoLog(), source.name, result.messages);
    if (std::none_of(result.messages.begin(), result.messages.end(), [](const CompileMessage& m) { return m.error; }))
      result.messages.push_back({source.name, 0, std::string("link failed: ") + program.getInfoLog(), true});
    return result;
  }
  glslang::SpvOptions spvOptions;
  spvOptions.validate = false;
  spv::SpvBuildLogger logger;
  glslang::GlslangToSpv(*program.getIntermediate(lang), result.spirv, &logger, &spvOptions);
  if (const std::string msg = logger.getAllMessages(); !msg.empty() && result.spirv.empty())
    result.messages.push_back({source.name, 0, msg, true});
  return result;
}

CompileResult compileEmbedded(std::string_view path, ShaderStage stage, const CompileOptions& options)
{
  const auto text = findEmbedded(path);
  if (!text) throw Error("shader " + std::string(path) + " is not embedded in this binary");
  return compileGlsl(ShaderSource{std::string(path), std::string(*text)}, stage, options);
}

std::string validateSpirv(const std::vector<uint32_t>& spirv)
{
  spvtools::SpirvTools tools(SPV_ENV_VULKAN_1_3);
  // Friendly names (%slRadiance for %123) are built for every id before the first check: 0.2 s of
  // the ray tracer's 21k words, against 6 ms without. Only a refused module is checked with them.
  spvtools::ValidatorOptions plain;
  plain.SetFriendlyNames(false);
  if (tools.Validate(spirv.data(), spirv.size(), plain)) return "";
  std::string messages;
  tools.SetMessageConsumer([&](spv_message_level_t, const char*, const spv_position_t& pos, const char* msg) {
    messages += "word " + std::to_string(pos.index) + ": " + msg + "\n";
  });
  if (tools.Validate(spirv)) return "";
  return messages.empty() ? "invalid SPIR-V" : messages;
}

}  // namespace shadelab
