// Validation of the glTF JSON before tinygltf parses it: every index, every range, every
// type/componentType combination and every count, each error naming its JSON path. tinygltf 2.7
// checks little of this (and reads image bufferViews unchecked), so nothing reaches it unvalidated.
#include <cctype>
#include <cmath>
#include <set>

#include "scene/gltf_tinygltf.h"

#include "scene/gltf_internal.h"

namespace shadelab::gltf {
namespace {

constexpr int kByte = TINYGLTF_COMPONENT_TYPE_BYTE, kUByte = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
              kShort = TINYGLTF_COMPONENT_TYPE_SHORT, kUShort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
              kUInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;

const std::set<std::string> kSupportedExtensions = {"KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_materials_ior",
                                                    "KHR_materials_transmission", "KHR_mesh_quantization"};

struct AccessorInfo {
  int componentType = 0;
  int type = 0;  // tinygltf code, 0 for unknown
  bool normalized = false;
  uint64_t count = 0;
  bool hasView = false;
  uint32_t view = 0;
  std::optional<uint32_t> noDataBuffer;  // reads a placeholder buffer
};

struct ViewInfo {
  uint64_t byteLength = 0;
  std::optional<uint64_t> byteStride;
  bool noData = false;  // over a placeholder buffer: an error only when something reads it
  uint32_t buffer = 0;
};

std::string componentName(int ct)
{
  switch (ct) {
    case kByte: return "BYTE";
    case kUByte: return "UNSIGNED_BYTE";
    case kShort: return "SHORT";
    case kUShort: return "UNSIGNED_SHORT";
    case kUInt: return "UNSIGNED_INT";
    case kFloat: return "FLOAT";
    default: return cat("componentType ", ct);
  }
}

std::string typeName(int type)
{
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "unknown type";
  }
}

int typeCode(const std::string& s)
{
  if (s == "SCALAR") return TINYGLTF_TYPE_SCALAR;
  if (s == "VEC2") return TINYGLTF_TYPE_VEC2;
  if (s == "VEC3") return TINYGLTF_TYPE_VEC3;
  if (s == "VEC4") return TINYGLTF_TYPE_VEC4;
  if (s == "MAT2") return TINYGLTF_TYPE_MAT2;
  if (s == "MAT3") return TINYGLTF_TYPE_MAT3;
  if (s == "MAT4") return TINYGLTF_TYPE_MAT4;
  return 0;
}

// Typed access to JSON members, failing with the member's path.
class Reader {
public:
  explicit Reader(Context& ctx) : ctx_(ctx) {}
  Context& ctx() const { return ctx_; }

  const Json* member(const Json& obj, const char* key) const
  {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }

  const Json* object(const Json& obj, const char* key, const std::string& path, bool required = false) const
  {
    const Json* v = member(obj, key);
    if (!v) {
      if (required) ctx_.fail(at(path, key), "required object missing");
      return nullptr;
    }
    if (!v->is_object()) ctx_.fail(at(path, key), "must be an object");
    return v;
  }

  // An array whose elements must all be objects (the top-level glTF arrays).
  const Json* objectArray(const Json& obj, const char* key, const std::string& path, bool required = false) const
  {
    const Json* v = member(obj, key);
    if (!v) {
      if (required) ctx_.fail(at(path, key), "required array missing");
      return nullptr;
    }
    if (!v->is_array()) ctx_.fail(at(path, key), "must be an array");
    for (size_t i = 0; i < v->size(); ++i)
      if (!(*v)[i].is_object()) ctx_.fail(at(at(path, key), i), "must be an object");
    return v;
  }

  std::optional<uint64_t> uint(const Json& obj, const char* key, const std::string& path, bool required = false, uint64_t min = 0,
                               uint64_t max = UINT64_MAX) const
  {
    const Json* v = member(obj, key);
    if (!v) {
      if (required) ctx_.fail(at(path, key), "required integer missing");
      return std::nullopt;
    }
    return uintValue(*v, at(path, key), min, max);
  }

  uint64_t uintValue(const Json& v, const std::string& path, uint64_t min = 0, uint64_t max = UINT64_MAX) const
  {
    if (!v.is_number_integer()) ctx_.fail(path, cat("must be an integer, not ", describe(v)));
    if (!v.is_number_unsigned()) ctx_.fail(path, cat(v.get<int64_t>(), " must not be negative"));
    const uint64_t u = v.get<uint64_t>();
    if (u < min) ctx_.fail(path, cat(u, " is below the minimum of ", min));
    if (u > max) ctx_.fail(path, cat(u, " exceeds the maximum of ", max));
    return u;
  }

  // An index into a top-level array of `size` elements named `array`.
  std::optional<uint32_t> index(const Json& obj, const char* key, const std::string& path, size_t size, const char* array,
                                bool required = false) const
  {
    const Json* v = member(obj, key);
    if (!v) {
      if (required) ctx_.fail(at(path, key), cat("required index into ", array, " missing"));
      return std::nullopt;
    }
    return indexValue(*v, at(path, key), size, array);
  }

  uint32_t indexValue(const Json& v, const std::string& path, size_t size, const char* array) const
  {
    if (!v.is_number_integer()) ctx_.fail(path, cat("must be an index into ", array, ", not ", describe(v)));
    if (!v.is_number_unsigned() || v.get<uint64_t>() >= size)
      ctx_.fail(path, cat(v.dump(), " is not a valid index: the file has ", size, " ", array));
    return uint32_t(v.get<uint64_t>());
  }

  std::optional<double> number(const Json& obj, const char* key, const std::string& path, bool required = false) const
  {
    const Json* v = member(obj, key);
    if (!v) {
      if (required) ctx_.fail(at(path, key), "required number missing");
      return std::nullopt;
    }
    if (!v->is_number()) ctx_.fail(at(path, key), cat("must be a number, not ", describe(*v)));
    return v->get<double>();
  }

  std::optional<std::string> string(const Json& obj, const char* key, const std::string& path, bool required = false) const
  {
    const Json* v = member(obj, key);
    if (!v) {
      if (required) ctx_.fail(at(path, key), "required string missing");
      return std::nullopt;
    }
    if (!v->is_string()) ctx_.fail(at(path, key), cat("must be a string, not ", describe(*v)));
    return v->get<std::string>();
  }

  void boolean(const Json& obj, const char* key, const std::string& path) const
  {
    const Json* v = member(obj, key);
    if (v && !v->is_boolean()) ctx_.fail(at(path, key), cat("must be true or false, not ", describe(*v)));
  }

  // A fixed-length array of finite numbers.
  void numbers(const Json& obj, const char* key, const std::string& path, size_t length) const
  {
    const Json* v = member(obj, key);
    if (!v) return;
    if (!v->is_array() || v->size() != length) ctx_.fail(at(path, key), cat("must be an array of ", length, " numbers"));
    for (size_t i = 0; i < length; ++i) {
      const Json& e = (*v)[i];
      if (!e.is_number() || !std::isfinite(e.get<double>()))
        ctx_.fail(at(at(path, key), i), cat("must be a finite number, not ", describe(e)));
    }
  }

  static std::string describe(const Json& v)
  {
    std::string s = v.dump();
    return s.size() > 40 ? s.substr(0, 40) + "..." : s;
  }

private:
  Context& ctx_;
};

size_t arraySize(const Json* array) { return array ? array->size() : 0; }

// The spec's attribute table (3.7.2.1), widened by KHR_mesh_quantization when the file uses it.
std::string checkAttributeFormat(const std::string& semantic, const AccessorInfo& a, bool quantized)
{
  const int ct = a.componentType;
  const bool n = a.normalized;
  auto is = [&](int c, bool norm) { return ct == c && n == norm; };
  bool ok = false;
  std::string expected;
  const std::string base = semantic.substr(0, semantic.find('_'));
  if (semantic == "POSITION") {
    ok = a.type == TINYGLTF_TYPE_VEC3 &&
         (ct == kFloat || (quantized && (ct == kByte || ct == kUByte || ct == kShort || ct == kUShort)));
    expected = quantized ? "VEC3 of FLOAT, BYTE, UNSIGNED_BYTE, SHORT or UNSIGNED_SHORT" : "VEC3 of FLOAT";
  } else if (semantic == "NORMAL") {
    ok = a.type == TINYGLTF_TYPE_VEC3 && (ct == kFloat || (quantized && (is(kByte, true) || is(kShort, true))));
    expected = quantized ? "VEC3 of FLOAT or normalized BYTE/SHORT" : "VEC3 of FLOAT";
  } else if (semantic == "TANGENT") {
    ok = a.type == TINYGLTF_TYPE_VEC4 && (ct == kFloat || (quantized && (is(kByte, true) || is(kShort, true))));
    expected = quantized ? "VEC4 of FLOAT or normalized BYTE/SHORT" : "VEC4 of FLOAT";
  } else if (base == "TEXCOORD") {
    ok = a.type == TINYGLTF_TYPE_VEC2 && (ct == kFloat || is(kUByte, true) || is(kUShort, true) ||
                                          (quantized && (ct == kByte || ct == kShort || ct == kUByte || ct == kUShort)));
    expected = quantized ? "VEC2 of FLOAT, BYTE, UNSIGNED_BYTE, SHORT or UNSIGNED_SHORT"
                         : "VEC2 of FLOAT or normalized UNSIGNED_BYTE/UNSIGNED_SHORT";
  } else if (base == "COLOR") {
    ok =
      (a.type == TINYGLTF_TYPE_VEC3 || a.type == TINYGLTF_TYPE_VEC4) && (ct == kFloat || is(kUByte, true) || is(kUShort, true));
    expected = "VEC3 or VEC4 of FLOAT or normalized UNSIGNED_BYTE/UNSIGNED_SHORT";
  } else if (base == "JOINTS") {
    ok = a.type == TINYGLTF_TYPE_VEC4 && (is(kUByte, false) || is(kUShort, false));
    expected = "VEC4 of UNSIGNED_BYTE or UNSIGNED_SHORT";
  } else if (base == "WEIGHTS") {
    ok = a.type == TINYGLTF_TYPE_VEC4 && (ct == kFloat || is(kUByte, true) || is(kUShort, true));
    expected = "VEC4 of FLOAT or normalized UNSIGNED_BYTE/UNSIGNED_SHORT";
  } else {
    return {};  // custom or unknown: not read
  }
  if (ok) return {};
  return cat("is ", typeName(a.type), " of ", n ? "normalized " : "", componentName(ct), "; ", semantic, " must be ", expected);
}

bool knownSemantic(const std::string& s)
{
  if (s == "POSITION" || s == "NORMAL" || s == "TANGENT") return true;
  for (const char* prefix : {"TEXCOORD_", "COLOR_", "JOINTS_", "WEIGHTS_"}) {
    const std::string p = prefix;
    if (s.size() > p.size() && s.starts_with(p) && std::all_of(s.begin() + long(p.size()), s.end(), ::isdigit) &&
        (s.size() == p.size() + 1 || s[p.size()] != '0'))
      return true;
  }
  return false;
}

void checkAsset(const Reader& r, const Json& doc)
{
  Context& ctx = r.ctx();
  const Json* asset = r.object(doc, "asset", "", true);
  const std::string version = *r.string(*asset, "version", "asset", true);
  if (!version.starts_with("2.")) ctx.fail("asset.version", cat("'", version, "': only glTF 2.x is supported"));
  if (auto minVersion = r.string(*asset, "minVersion", "asset"); minVersion && *minVersion != "2.0")
    ctx.fail("asset.minVersion", cat("the file needs glTF ", *minVersion, "; shadelab reads 2.0"));
}

// extensionsUsed and extensionsRequired; returns every extension named in either.
std::set<std::string> checkExtensions(const Reader& r, const Json& doc)
{
  Context& ctx = r.ctx();
  std::set<std::string> used;
  for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
    const Json* list = r.member(doc, key);
    if (!list) continue;
    if (!list->is_array()) ctx.fail(key, "must be an array of strings");
    for (size_t i = 0; i < list->size(); ++i) {
      const Json& e = (*list)[i];
      if (!e.is_string()) ctx.fail(at(key, i), "must be a string");
      used.insert(e.get<std::string>());
      if (std::string(key) == "extensionsRequired" && !kSupportedExtensions.contains(e.get<std::string>()))
        ctx.fail(at(key, i), cat("the file requires the extension ", e.get<std::string>(),
                                 ", which shadelab does not support (supported: KHR_lights_punctual, "
                                 "KHR_materials_emissive_strength, KHR_materials_ior, KHR_materials_transmission, "
                                 "KHR_mesh_quantization)"));
    }
  }
  return used;
}

// Every top-level array is an array of objects; the ones shadelab ignores are a warning.
void checkTopLevelArrays(const Reader& r, const Json& doc)
{
  Context& ctx = r.ctx();
  for (const char* key : {"accessors", "animations", "buffers", "bufferViews", "cameras", "images", "materials", "meshes",
                          "nodes", "samplers", "scenes", "skins", "textures"})
    r.objectArray(doc, key, "");
  if (arraySize(r.member(doc, "animations"))) ctx.warn("animations", "animations are ignored");
  if (arraySize(r.member(doc, "skins"))) ctx.warn("skins", "skins are ignored (meshes render in their bind pose)");
}

// Fills out.bufferBytes, out.placeholderBuffer and out.allowedFiles; rewrites the URIs tinygltf
// cannot read itself.
void checkBuffers(const Reader& r, Json& doc, const std::optional<GlbChunks>& glb, Prepass& out)
{
  Context& ctx = r.ctx();
  const GltfLimits& limits = ctx.options.limits;
  Json* buffers = doc.contains("buffers") ? &doc["buffers"] : nullptr;
  if (!buffers) return;
  for (size_t i = 0; i < buffers->size(); ++i) {
    Json& b = (*buffers)[i];
    const std::string path = at("buffers", i);
    const uint64_t byteLength = *r.uint(b, "byteLength", path, true, 1, limits.maxFileBytes);
    const auto uri = r.string(b, "uri", path);
    bool placeholder = false;
    if (!uri) {
      if (glb && i == 0) {
        if (!glb->bin) ctx.fail(path, "no uri, and the GLB has no BIN chunk to hold the buffer");
        if (byteLength > glb->bin->size())
          ctx.fail(at(path, "byteLength"), cat(byteLength, " exceeds the GLB BIN chunk (", glb->bin->size(), " bytes)"));
      } else {
        // No data (a placeholder for an extension); tinygltf would fail or misread the GLB BIN
        // chunk, so hand it one byte and refuse any bufferView that uses it.
        placeholder = true;
        b["uri"] =
          base64DataUri(std::vector<uint8_t>(size_t(std::min<uint64_t>(byteLength, 1u << 20)), 0), "application/octet-stream");
        b["byteLength"] = std::min<uint64_t>(byteLength, 1u << 20);
        out.patched = true;
      }
    } else if (isDataUri(*uri)) {
      const DataUri data = checkDataUri(ctx, at(path, "uri"), *uri);
      if (data.decodedSize != byteLength)
        ctx.fail(at(path, "byteLength"), cat(byteLength, " but the data URI holds ", data.decodedSize, " bytes"));
      if (!data.tinygltfReadable) {
        b["uri"] = base64DataUri(data.bytes, "application/octet-stream");
        out.patched = true;
      }
    } else {
      const std::filesystem::path file = resolveFileUri(ctx, at(path, "uri"), *uri);
      std::error_code ec;
      const uint64_t size = std::filesystem::file_size(file, ec);
      if (ec || size < byteLength)
        ctx.fail(at(path, "byteLength"), cat(byteLength, " but ", file.filename().string(), " has only ", size, " bytes"));
      if (size > limits.maxFileBytes)
        ctx.fail(at(path, "uri"),
                 cat(file.filename().string(), " has ", size, " bytes, over the limit of ", limits.maxFileBytes));
      out.allowedFiles[tinygltfDecodedUri(*uri)] = AllowedFile{file, byteLength};
    }
    out.bufferBytes.push_back(placeholder ? std::min<uint64_t>(byteLength, 1u << 20) : byteLength);
    out.placeholderBuffer.push_back(placeholder);
  }
}

// Needs the buffers' sizes (checkBuffers).
std::vector<ViewInfo> checkBufferViews(const Reader& r, const Json& doc, const Prepass& out)
{
  Context& ctx = r.ctx();
  std::vector<ViewInfo> views;
  const Json* list = r.member(doc, "bufferViews");
  if (!list) return views;
  for (size_t i = 0; i < list->size(); ++i) {
    const Json& v = (*list)[i];
    const std::string path = at("bufferViews", i);
    const uint32_t buffer = *r.index(v, "buffer", path, out.bufferBytes.size(), "buffers", true);
    const uint64_t byteOffset = r.uint(v, "byteOffset", path).value_or(0);
    const uint64_t byteLength = *r.uint(v, "byteLength", path, true, 1);
    ViewInfo info{byteLength, r.uint(v, "byteStride", path, false, 4, 252)};
    if (info.byteStride && *info.byteStride % 4 != 0)
      ctx.fail(at(path, "byteStride"), cat(*info.byteStride, " is not a multiple of 4"));
    if (auto target = r.uint(v, "target", path); target && *target != 34962 && *target != 34963)
      ctx.warn(at(path, "target"), cat(*target, " is not ARRAY_BUFFER or ELEMENT_ARRAY_BUFFER; ignored"));
    if (info.byteStride && *info.byteStride > byteLength)
      ctx.fail(at(path, "byteStride"), cat(*info.byteStride, " exceeds the view's byteLength ", byteLength));
    if (info.byteStride && v.value("target", 0) == 34963)
      ctx.fail(at(path, "byteStride"), "an index buffer view (target ELEMENT_ARRAY_BUFFER) must not have a byteStride");
    info.noData = out.placeholderBuffer[buffer];
    info.buffer = buffer;
    const uint64_t size = out.bufferBytes[buffer];
    if (byteOffset > size || byteLength > size - byteOffset)
      ctx.fail(at(path, "byteLength"),
               cat("byteOffset ", byteOffset, " + byteLength ", byteLength, " exceed buffers[", buffer, "] (", size, " bytes)"));
    views.push_back(info);
  }
  return views;
}

// An accessor's sparse object, `element` bytes per value; notes a placeholder buffer in `info`.
void checkSparse(const Reader& r, const Json& sparse, const std::string& sp, const std::vector<ViewInfo>& views, uint64_t element,
                 AccessorInfo& info)
{
  Context& ctx = r.ctx();
  const uint64_t count = *r.uint(sparse, "count", sp, true, 1);
  if (count > info.count) ctx.fail(at(sp, "count"), cat(count, " exceeds the accessor's count of ", info.count));
  const Json* indices = r.object(sparse, "indices", sp, true);
  const Json* values = r.object(sparse, "values", sp, true);
  const std::string ip = at(sp, "indices"), vp = at(sp, "values");
  const uint32_t iv = *r.index(*indices, "bufferView", ip, views.size(), "bufferViews", true);
  const uint32_t vv = *r.index(*values, "bufferView", vp, views.size(), "bufferViews", true);
  const uint64_t io = r.uint(*indices, "byteOffset", ip, false, 0, INT32_MAX).value_or(0);
  const uint64_t vo = r.uint(*values, "byteOffset", vp, false, 0, INT32_MAX).value_or(0);
  const int ict = int(*r.uint(*indices, "componentType", ip, true));
  if (ict != kUByte && ict != kUShort && ict != kUInt)
    ctx.fail(at(ip, "componentType"), cat(ict, ": sparse indices must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT"));
  for (auto [view2, p2] : {std::pair{iv, ip}, std::pair{vv, vp}}) {
    if (views[view2].noData) info.noDataBuffer = views[view2].buffer;
    if (views[view2].byteStride)
      ctx.fail(at(p2, "bufferView"), cat("bufferViews[", view2, "] has a byteStride; sparse data must be tightly packed"));
  }
  if (io + count * componentSize(ict) > views[iv].byteLength)
    ctx.fail(at(sp, "count"), cat(count, " sparse indices of ", componentSize(ict), " bytes from byteOffset ", io,
                                  " exceed bufferView ", iv, " (", views[iv].byteLength, " bytes)"));
  if (vo + count * element > views[vv].byteLength)
    ctx.fail(at(sp, "count"), cat(count, " sparse values of ", element, " bytes from byteOffset ", vo, " exceed bufferView ", vv,
                                  " (", views[vv].byteLength, " bytes)"));
}

// Fills out.unknownAccessorType; an accessor of unknown type is patched to SCALAR for tinygltf.
std::vector<AccessorInfo> checkAccessors(const Reader& r, Json& doc, const std::vector<ViewInfo>& views, Prepass& out)
{
  Context& ctx = r.ctx();
  const GltfLimits& limits = ctx.options.limits;
  std::vector<AccessorInfo> accessors;
  Json* list = doc.contains("accessors") ? &doc["accessors"] : nullptr;
  if (!list) return accessors;
  for (size_t i = 0; i < list->size(); ++i) {
    Json& a = (*list)[i];
    const std::string path = at("accessors", i);
    AccessorInfo info;
    info.componentType = int(*r.uint(a, "componentType", path, true));
    if (!componentSize(info.componentType) || info.componentType == TINYGLTF_COMPONENT_TYPE_INT)
      ctx.fail(at(path, "componentType"), cat(info.componentType, " is not a glTF 2.0 component type"));
    info.count = *r.uint(a, "count", path, true, 1);
    const std::string type = *r.string(a, "type", path, true);
    info.type = typeCode(type);
    r.boolean(a, "normalized", path);
    info.normalized = a.value("normalized", false);
    r.numbers(a, "min", path, a.contains("min") && a["min"].is_array() ? a["min"].size() : 0);
    r.numbers(a, "max", path, a.contains("max") && a["max"].is_array() ? a["max"].size() : 0);
    const auto view = r.index(a, "bufferView", path, views.size(), "bufferViews");
    info.hasView = view.has_value();
    info.view = view.value_or(0);
    if (view && views[*view].noData) info.noDataBuffer = views[*view].buffer;
    const uint64_t byteOffset = r.uint(a, "byteOffset", path).value_or(0);
    out.unknownAccessorType.push_back(info.type == 0);
    if (info.type == 0) {
      // Unknown types are a warning for glTF-Validator; tinygltf refuses them, so make it a
      // SCALAR for tinygltf and refuse only its use.
      ctx.warn(at(path, "type"), cat("'", type, "' is not an accessor type; the accessor is unusable"));
      a["type"] = "SCALAR";
      a.erase("sparse");
      out.patched = true;
      accessors.push_back(info);
      continue;
    }
    const uint64_t element = elementSize(info.componentType, info.type);
    if (view) {
      const ViewInfo& v = views[*view];
      const uint64_t stride = v.byteStride.value_or(element);
      if (stride < element)
        ctx.fail(path, cat("elements of ", element, " bytes do not fit bufferViews[", *view, "].byteStride ", stride));
      // byteOffset + stride * (count - 1) + last <= byteLength, without overflow; the last element
      // ends with its last column, without that column's padding.
      const uint64_t last = lastElementSize(info.componentType, info.type);
      const bool fits = byteOffset <= v.byteLength && last <= v.byteLength - byteOffset &&
                        info.count - 1 <= (v.byteLength - byteOffset - last) / stride;
      if (!fits)
        ctx.fail(at(path, "count"),
                 cat(info.count, " elements of ", element, " bytes", stride != element ? cat(" at a stride of ", stride) : "",
                     byteOffset ? cat(" from byteOffset ", byteOffset) : "", " exceed bufferView ", *view, " (", v.byteLength,
                     " bytes)"));
    }
    if (info.count > limits.maxAccessorElements)
      ctx.fail(at(path, "count"), cat(info.count, " elements exceed the limit of ", limits.maxAccessorElements));
    if (!view && info.count > limits.maxZeroAccessorElements)
      ctx.fail(at(path, "count"), cat(info.count, " elements without a bufferView (implicit zeros) exceed the limit of ",
                                      limits.maxZeroAccessorElements));
    if (const Json* sparse = r.object(a, "sparse", path)) checkSparse(r, *sparse, at(path, "sparse"), views, element, info);
    accessors.push_back(info);
  }
  return accessors;
}

// tinygltf reads image bufferViews before anything else checks them, so their ranges are checked
// here; external files join out.allowedFiles.
void checkImages(const Reader& r, Json& doc, const std::vector<ViewInfo>& views, Prepass& out)
{
  Context& ctx = r.ctx();
  Json* list = doc.contains("images") ? &doc["images"] : nullptr;
  if (!list) return;
  for (size_t i = 0; i < list->size(); ++i) {
    const Json& img = (*list)[i];
    const std::string path = at("images", i);
    const auto uri = r.string(img, "uri", path);
    const auto view = r.index(img, "bufferView", path, views.size(), "bufferViews");
    if (uri.has_value() == view.has_value()) ctx.fail(path, "must have exactly one of uri and bufferView");
    r.string(img, "mimeType", path);
    if (uri && isDataUri(*uri)) {
      const DataUri data = checkDataUri(ctx, at(path, "uri"), *uri);
      if (!data.tinygltfReadable) {
        (*list)[i]["uri"] = base64DataUri(data.bytes, "image/png");  // the decoder sniffs the format
        out.patched = true;
      }
    } else if (uri) {
      out.allowedFiles.try_emplace(tinygltfDecodedUri(*uri), AllowedFile{resolveFileUri(ctx, at(path, "uri"), *uri), {}});
    } else if (views[*view].noData) {
      ctx.fail(at(path, "bufferView"),
               cat("bufferViews[", *view, "] is over buffers[", views[*view].buffer, "], which has no data"));
    } else if (views[*view].byteLength > uint64_t(INT32_MAX)) {
      ctx.fail(at(path, "bufferView"), "an image of 2 GiB or more");
    }
  }
}

// Invalid filter and wrap values are a warning: the default is used.
void checkSamplers(const Reader& r, const Json& doc)
{
  const Json* list = r.member(doc, "samplers");
  if (!list) return;
  static const std::set<uint64_t> mag = {9728, 9729}, min = {9728, 9729, 9984, 9985, 9986, 9987}, wrap = {10497, 33071, 33648};
  for (size_t i = 0; i < list->size(); ++i) {
    const std::string path = at("samplers", i);
    for (auto [key, valid] :
         {std::pair{"magFilter", &mag}, std::pair{"minFilter", &min}, std::pair{"wrapS", &wrap}, std::pair{"wrapT", &wrap}})
      if (const auto v = r.uint((*list)[i], key, path); v && !valid->contains(*v))
        r.ctx().warn(at(path, key), cat(*v, " is not a valid value; the default is used"));
  }
}

void checkTextures(const Reader& r, const Json& doc)
{
  const Json* list = r.member(doc, "textures");
  if (!list) return;
  const size_t imageCount = arraySize(r.member(doc, "images")), samplerCount = arraySize(r.member(doc, "samplers"));
  for (size_t i = 0; i < list->size(); ++i) {
    const std::string path = at("textures", i);
    r.index((*list)[i], "source", path, imageCount, "images");
    r.index((*list)[i], "sampler", path, samplerCount, "samplers");
  }
}

// A material's textureInfo (or normal/occlusion textureInfo) member `key`, if present.
void checkTextureInfo(const Reader& r, const Json& owner, const char* key, const std::string& ownerPath, size_t textureCount)
{
  if (const Json* t = r.object(owner, key, ownerPath)) {
    r.index(*t, "index", at(ownerPath, key), textureCount, "textures", true);
    r.uint(*t, "texCoord", at(ownerPath, key), false, 0, 255);
    r.number(*t, "scale", at(ownerPath, key));
    r.number(*t, "strength", at(ownerPath, key));
  }
}

void checkMaterials(const Reader& r, const Json& doc)
{
  Context& ctx = r.ctx();
  const Json* list = r.member(doc, "materials");
  if (!list) return;
  const size_t textureCount = arraySize(r.member(doc, "textures"));
  for (size_t i = 0; i < list->size(); ++i) {
    const Json& m = (*list)[i];
    const std::string path = at("materials", i);
    if (const Json* pbr = r.object(m, "pbrMetallicRoughness", path)) {
      const std::string pp = at(path, "pbrMetallicRoughness");
      r.numbers(*pbr, "baseColorFactor", pp, 4);
      r.number(*pbr, "metallicFactor", pp);
      r.number(*pbr, "roughnessFactor", pp);
      checkTextureInfo(r, *pbr, "baseColorTexture", pp, textureCount);
      checkTextureInfo(r, *pbr, "metallicRoughnessTexture", pp, textureCount);
    }
    for (const char* key : {"normalTexture", "occlusionTexture", "emissiveTexture"})
      checkTextureInfo(r, m, key, path, textureCount);
    r.numbers(m, "emissiveFactor", path, 3);
    r.boolean(m, "doubleSided", path);
    if (auto mode = r.string(m, "alphaMode", path); mode && *mode != "OPAQUE" && *mode != "MASK" && *mode != "BLEND")
      ctx.fail(at(path, "alphaMode"), cat("'", *mode, "' is not OPAQUE, MASK or BLEND"));
    if (auto cutoff = r.number(m, "alphaCutoff", path); cutoff && !(*cutoff >= 0.0))
      ctx.fail(at(path, "alphaCutoff"), "must be >= 0");
    if (const Json* ext = r.object(m, "extensions", path)) {
      const std::string ep = at(path, "extensions");
      if (const Json* es = r.object(*ext, "KHR_materials_emissive_strength", ep))
        if (auto s = r.number(*es, "emissiveStrength", at(ep, "KHR_materials_emissive_strength"));
            s && !(*s >= 0.0 && std::isfinite(*s)))
          ctx.fail(at(at(ep, "KHR_materials_emissive_strength"), "emissiveStrength"), "must be a finite number >= 0");
      if (const Json* tr = r.object(*ext, "KHR_materials_transmission", ep)) {
        const std::string tp = at(ep, "KHR_materials_transmission");
        if (auto f = r.number(*tr, "transmissionFactor", tp); f && !(*f >= 0.0 && *f <= 1.0))
          ctx.fail(at(tp, "transmissionFactor"), "must be in [0, 1]");
        checkTextureInfo(r, *tr, "transmissionTexture", tp, textureCount);
      }
      if (const Json* io = r.object(*ext, "KHR_materials_ior", ep))
        if (auto v = r.number(*io, "ior", at(ep, "KHR_materials_ior")); v && !(*v == 0.0 || (*v >= 1.0 && std::isfinite(*v))))
          ctx.fail(at(at(ep, "KHR_materials_ior"), "ior"), "must be 0 (infinite) or a finite number >= 1");
    }
  }
}

// An accessor index that a primitive reads: it must be usable and have data.
uint32_t usedAccessor(const Reader& r, const Json& v, const std::string& path, const std::vector<AccessorInfo>& accessors)
{
  Context& ctx = r.ctx();
  const uint32_t a = r.indexValue(v, path, accessors.size(), "accessors");
  if (accessors[a].type == 0) ctx.fail(path, cat("accessors[", a, "] has an unknown type"));
  if (accessors[a].noDataBuffer)
    ctx.fail(path, cat("accessors[", a, "] reads buffers[", *accessors[a].noDataBuffer,
                       "], which has no data (no uri, and only a GLB's first buffer may omit it)"));
  return a;
}

// meshes[m].primitives[p]: attribute formats and counts, indices, material, mode, morph targets. A
// primitive whose indices have no bufferView draws nothing: it joins out.skippedPrimitives.
void checkPrimitive(const Reader& r, Json& doc, size_t m, size_t p, const std::vector<ViewInfo>& views,
                    const std::vector<AccessorInfo>& accessors, Prepass& out)
{
  Context& ctx = r.ctx();
  const std::string pp = at(at(at("meshes", m), "primitives"), p);
  const Json& prim = doc["meshes"][m]["primitives"][p];
  if (!prim.is_object()) ctx.fail(pp, "must be an object");
  const Json* attributes = r.object(prim, "attributes", pp, true);
  const std::string ap = at(pp, "attributes");
  std::optional<uint64_t> count;
  std::string countFrom;
  for (const auto& [semantic, value] : attributes->items()) {
    const uint32_t a = usedAccessor(r, value, at(ap, semantic), accessors);
    if (semantic.starts_with("_")) continue;
    if (!knownSemantic(semantic)) {
      ctx.warn(at(ap, semantic), "unknown attribute semantic; ignored");
      continue;
    }
    if (std::string e = checkAttributeFormat(semantic, accessors[a], out.quantized); !e.empty())
      ctx.fail(at(ap, semantic), cat("accessors[", a, "] ", e));
    if (count && *count != accessors[a].count)
      ctx.fail(at(ap, semantic), cat("accessors[", a, "] has ", accessors[a].count, " elements but ", countFrom, " has ", *count,
                                     "; all attributes need the same count"));
    count = accessors[a].count;
    countFrom = semantic;
  }
  if (const Json* indices = r.member(prim, "indices")) {
    const uint32_t a = usedAccessor(r, *indices, at(pp, "indices"), accessors);
    const AccessorInfo& info = accessors[a];
    if (info.type != TINYGLTF_TYPE_SCALAR || info.normalized ||
        (info.componentType != kUByte && info.componentType != kUShort && info.componentType != kUInt))
      ctx.fail(at(pp, "indices"), cat("accessors[", a, "] is ", typeName(info.type), " of ", info.normalized ? "normalized " : "",
                                      componentName(info.componentType),
                                      "; indices must be SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT"));
    if (!info.hasView) {
      // All-zero indices draw nothing, and tinygltf refuses them: drop the primitive.
      if (r.member(doc["accessors"][a], "sparse"))
        ctx.fail(at(pp, "indices"), cat("accessors[", a, "]: sparse indices without a bufferView are not supported"));
      ctx.warn(at(pp, "indices"), cat("accessors[", a, "] has no bufferView (all indices 0): nothing to draw; skipped"));
      out.skippedPrimitives.insert({m, p});
      doc["meshes"][m]["primitives"][p].erase("indices");
      out.patched = true;
    } else if (views[info.view].byteStride)
      ctx.fail(at(pp, "indices"), cat("accessors[", a, "] uses bufferViews[", info.view,
                                      "], which has a byteStride; indices must be tightly packed"));
  }
  r.index(prim, "material", pp, arraySize(r.member(doc, "materials")), "materials");
  r.uint(prim, "mode", pp, false, 0, 6);
  if (const Json* targets = r.member(prim, "targets")) {
    if (!targets->is_array()) ctx.fail(at(pp, "targets"), "must be an array");
    for (size_t t = 0; t < targets->size(); ++t) {
      const Json& target = (*targets)[t];
      if (!target.is_object()) ctx.fail(at(at(pp, "targets"), t), "must be an object");
      for (const auto& [semantic, value] : target.items())
        usedAccessor(r, value, at(at(at(pp, "targets"), t), semantic), accessors);
    }
  }
}

void checkMeshes(const Reader& r, Json& doc, const std::vector<ViewInfo>& views, const std::vector<AccessorInfo>& accessors,
                 Prepass& out)
{
  const Json* list = r.member(doc, "meshes");
  if (!list) return;
  for (size_t m = 0; m < list->size(); ++m) {
    const Json* prims = r.member((*list)[m], "primitives");
    if (!prims || !prims->is_array() || prims->empty())
      r.ctx().fail(at(at("meshes", m), "primitives"), "must be a non-empty array");
    for (size_t p = 0; p < prims->size(); ++p)
      checkPrimitive(r, doc, m, p, views, accessors, out);
  }
}

void checkCameras(const Reader& r, const Json& doc)
{
  Context& ctx = r.ctx();
  const Json* list = r.member(doc, "cameras");
  if (!list) return;
  for (size_t i = 0; i < list->size(); ++i) {
    const Json& c = (*list)[i];
    const std::string path = at("cameras", i);
    const std::string type = *r.string(c, "type", path, true);
    if (type == "perspective") {
      const Json* p = r.object(c, "perspective", path, true);
      const std::string pp = at(path, "perspective");
      const double yfov = *r.number(*p, "yfov", pp, true), znear = *r.number(*p, "znear", pp, true);
      if (!(yfov > 0.0 && yfov < 3.14159265358979)) ctx.fail(at(pp, "yfov"), cat(yfov, " is not in (0, pi)"));
      if (!(znear > 0.0 && std::isfinite(znear))) ctx.fail(at(pp, "znear"), cat(znear, " must be > 0"));
      if (auto zfar = r.number(*p, "zfar", pp); zfar && !(*zfar > znear && std::isfinite(*zfar)))
        ctx.fail(at(pp, "zfar"), cat(*zfar, " must be greater than znear (", znear, ")"));
      if (auto aspect = r.number(*p, "aspectRatio", pp); aspect && !(*aspect > 0.0 && std::isfinite(*aspect)))
        ctx.fail(at(pp, "aspectRatio"), cat(*aspect, " must be > 0"));
    } else if (type == "orthographic") {
      const Json* o = r.object(c, "orthographic", path, true);
      const std::string op = at(path, "orthographic");
      for (const char* key : {"xmag", "ymag"})
        if (const double v = *r.number(*o, key, op, true); v == 0.0 || !std::isfinite(v))
          ctx.fail(at(op, key), "must be a finite non-zero number");
      const double znear = *r.number(*o, "znear", op, true), zfar = *r.number(*o, "zfar", op, true);
      if (!(znear >= 0.0 && std::isfinite(znear))) ctx.fail(at(op, "znear"), cat(znear, " must be >= 0"));
      if (!(zfar > znear && std::isfinite(zfar)))
        ctx.fail(at(op, "zfar"), cat(zfar, " must be greater than znear (", znear, ")"));
    } else {
      ctx.fail(at(path, "type"), cat("'", type, "' is not perspective or orthographic"));
    }
  }
}

// extensions.KHR_lights_punctual.lights; returns how many there are.
size_t checkLights(const Reader& r, const Json& doc)
{
  Context& ctx = r.ctx();
  const Json* ext = r.object(doc, "extensions", "");
  const Json* lp = ext ? r.object(*ext, "KHR_lights_punctual", "extensions") : nullptr;
  const std::string base = "extensions.KHR_lights_punctual";
  const Json* lights = lp ? r.objectArray(*lp, "lights", base) : nullptr;
  if (!lights) return 0;
  for (size_t i = 0; i < lights->size(); ++i) {
    const Json& l = (*lights)[i];
    const std::string path = at(at(base, "lights"), i);
    const std::string type = *r.string(l, "type", path, true);
    if (type != "directional" && type != "point" && type != "spot")
      ctx.fail(at(path, "type"), cat("'", type, "' is not directional, point or spot"));
    r.numbers(l, "color", path, 3);
    if (auto v = r.number(l, "intensity", path); v && !(*v >= 0.0 && std::isfinite(*v)))
      ctx.fail(at(path, "intensity"), "must be a finite number >= 0");
    if (auto v = r.number(l, "range", path); v && !(*v > 0.0)) ctx.fail(at(path, "range"), "must be > 0");
    if (type == "spot") {
      const Json* spot = r.object(l, "spot", path, true);
      const std::string sp = at(path, "spot");
      const double inner = r.number(*spot, "innerConeAngle", sp).value_or(0.0);
      const double outer = r.number(*spot, "outerConeAngle", sp).value_or(0.7853981633974483);
      if (!(outer > 0.0 && outer <= 1.5707963267948966 + 1e-6))
        ctx.fail(at(sp, "outerConeAngle"), cat(outer, " is not in (0, pi/2]"));
      if (!(inner >= 0.0 && inner < outer)) ctx.fail(at(sp, "innerConeAngle"), cat(inner, " is not in [0, outerConeAngle)"));
    }
  }
  return lights->size();
}

// With one parent per node, a cycle is a parent chain that returns to where it started.
void checkNoCycle(const Context& ctx, const std::vector<int64_t>& parent)
{
  std::vector<uint8_t> state(parent.size(), 0);  // 0 unvisited, 1 on the current chain, 2 done
  for (size_t n = 0; n < parent.size(); ++n) {
    std::vector<size_t> chain;
    int64_t cur = int64_t(n);
    while (cur >= 0 && state[size_t(cur)] == 0) {
      state[size_t(cur)] = 1;
      chain.push_back(size_t(cur));
      cur = parent[size_t(cur)];
    }
    if (cur >= 0 && state[size_t(cur)] == 1) {
      std::string loop;
      for (size_t k = 0; k < chain.size() && k < 8; ++k)
        loop += cat(k ? " <- " : "", "nodes[", chain[k], "]");
      ctx.fail(at(at("nodes", size_t(cur)), "children"), cat("a cycle in the node graph: ", loop, " <- ..."));
    }
    for (size_t c : chain)
      state[c] = 2;
  }
}

// Indices, transforms, and a forest (one parent each, no cycle). Returns each node's parent, -1
// for a root.
std::vector<int64_t> checkNodes(const Reader& r, const Json& doc, size_t lightCount)
{
  Context& ctx = r.ctx();
  const Json* nodes = r.member(doc, "nodes");
  const size_t nodeCount = arraySize(nodes);
  const size_t meshCount = arraySize(r.member(doc, "meshes")), cameraCount = arraySize(r.member(doc, "cameras"));
  std::vector<int64_t> parent(nodeCount, -1);
  for (size_t n = 0; n < nodeCount; ++n) {
    const Json& node = (*nodes)[n];
    const std::string path = at("nodes", n);
    r.index(node, "mesh", path, meshCount, "meshes");
    r.index(node, "camera", path, cameraCount, "cameras");
    r.index(node, "skin", path, arraySize(r.member(doc, "skins")), "skins");
    r.numbers(node, "matrix", path, 16);
    r.numbers(node, "translation", path, 3);
    r.numbers(node, "rotation", path, 4);
    r.numbers(node, "scale", path, 3);
    if (const Json* ext = r.object(node, "extensions", path))
      if (const Json* lp = r.object(*ext, "KHR_lights_punctual", at(path, "extensions")))
        r.index(*lp, "light", at(at(path, "extensions"), "KHR_lights_punctual"), lightCount,
                "lights in extensions.KHR_lights_punctual.lights", true);
    if (const Json* children = r.member(node, "children")) {
      if (!children->is_array()) ctx.fail(at(path, "children"), "must be an array of node indices");
      for (size_t k = 0; k < children->size(); ++k) {
        const std::string cp = at(at(path, "children"), k);
        const uint32_t c = r.indexValue((*children)[k], cp, nodeCount, "nodes");
        if (c == n) ctx.fail(cp, cat("nodes[", n, "] lists itself as a child: a cycle in the node graph"));
        if (parent[c] >= 0)
          ctx.fail(cp, cat("nodes[", c, "] is already a child of nodes[", parent[c],
                           "]; a node may have one parent (instance meshes, not nodes)"));
        parent[c] = int64_t(n);
      }
    }
  }
  checkNoCycle(ctx, parent);
  return parent;
}

// Each scene lists root nodes only; the document's `scene` is an index into scenes.
void checkScenes(const Reader& r, const Json& doc, const std::vector<int64_t>& parent)
{
  Context& ctx = r.ctx();
  const size_t sceneCount = arraySize(r.member(doc, "scenes"));
  if (const Json* list = r.member(doc, "scenes")) {
    for (size_t s = 0; s < list->size(); ++s) {
      const std::string path = at("scenes", s);
      if (const Json* roots = r.member((*list)[s], "nodes")) {
        if (!roots->is_array()) ctx.fail(at(path, "nodes"), "must be an array of node indices");
        for (size_t k = 0; k < roots->size(); ++k) {
          const uint32_t n = r.indexValue((*roots)[k], at(at(path, "nodes"), k), parent.size(), "nodes");
          if (parent[n] >= 0)
            ctx.fail(at(at(path, "nodes"), k), cat("nodes[", n, "] is a child of nodes[", parent[n], "], not a root node"));
        }
      }
    }
  }
  r.index(doc, "scene", "", sceneCount, "scenes");
}

}  // namespace

// In dependency order: each check may use what the ones before it returned, and the first error
// ends the validation, so the order also decides which of several errors a file reports.
Prepass validateJson(Context& ctx, Json& doc, const std::optional<GlbChunks>& glb)
{
  const Reader r(ctx);
  Prepass out;
  checkAsset(r, doc);
  out.quantized = checkExtensions(r, doc).contains("KHR_mesh_quantization");
  checkTopLevelArrays(r, doc);
  checkBuffers(r, doc, glb, out);
  const std::vector<ViewInfo> views = checkBufferViews(r, doc, out);
  const std::vector<AccessorInfo> accessors = checkAccessors(r, doc, views, out);
  checkImages(r, doc, views, out);
  checkSamplers(r, doc);
  checkTextures(r, doc);
  checkMaterials(r, doc);
  checkMeshes(r, doc, views, accessors, out);
  checkCameras(r, doc);
  const size_t lightCount = checkLights(r, doc);
  const std::vector<int64_t> parent = checkNodes(r, doc, lightCount);
  checkScenes(r, doc, parent);
  return out;
}

}  // namespace shadelab::gltf
