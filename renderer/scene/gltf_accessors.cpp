// Accessor decoding: every component type (normalized integers per the spec's formulas), byteStride,
// sparse substitution. validateJson checked every range; the reads re-check against the loaded data
// as a second line of defence, which costs nothing next to the decoding.
#include <algorithm>
#include <cstring>

#include "scene/gltf_tinygltf.h"

#include "scene/gltf_internal.h"

namespace shadelab::gltf {
namespace {

template <class T>
T load(const uint8_t* p)
{
  T v;
  std::memcpy(&v, p, sizeof v);  // glTF data may be unaligned
  return v;
}

float decodeFloat(const uint8_t* p, int componentType, bool normalized)
{
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return load<float>(p);
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const float v = float(load<int8_t>(p));
      return normalized ? std::max(v / 127.0f, -1.0f) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      const float v = float(load<uint8_t>(p));
      return normalized ? v / 255.0f : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      const float v = float(load<int16_t>(p));
      return normalized ? std::max(v / 32767.0f, -1.0f) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      const float v = float(load<uint16_t>(p));
      return normalized ? v / 65535.0f : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      const double v = double(load<uint32_t>(p));
      return float(normalized ? v / 4294967295.0 : v);
    }
    default: return 0.0f;
  }
}

uint32_t decodeUint(const uint8_t* p, int componentType)
{
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return load<uint8_t>(p);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return load<uint16_t>(p);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return load<uint32_t>(p);
    default: return 0;
  }
}

// The bytes of [offset, offset + length) of a bufferView, or a failure naming the accessor.
const uint8_t* viewBytes(const Context& ctx, const tinygltf::Model& model, int view, uint64_t offset, uint64_t length,
                         const std::string& path)
{
  const tinygltf::BufferView& v = model.bufferViews.at(size_t(view));
  const std::span<const uint8_t> b = ctx.bufferData.at(size_t(v.buffer));
  if (v.byteOffset > b.size() || v.byteLength > b.size() - v.byteOffset || offset > v.byteLength ||
      length > v.byteLength - offset)
    ctx.fail(path, cat("bufferViews[", view, "] does not hold the accessor's data"));
  return b.data() + v.byteOffset + offset;
}

// Calls put(element, component, pointer) for the accessor's dense data, then for its sparse values.
template <class Put>
void forEachComponent(const Context& ctx, const tinygltf::Model& model, const tinygltf::Accessor& a, const std::string& path,
                      Put put)
{
  const uint32_t comps = componentCount(a.type), csize = componentSize(a.componentType);
  const uint64_t element = elementSize(a.componentType, a.type);
  if (a.bufferView >= 0) {
    const tinygltf::BufferView& v = model.bufferViews.at(size_t(a.bufferView));
    const uint64_t stride = v.byteStride ? v.byteStride : element;
    const uint8_t* base =
      viewBytes(ctx, model, a.bufferView, a.byteOffset, stride * (a.count - 1) + lastElementSize(a.componentType, a.type), path);
    for (size_t i = 0; i < a.count; ++i)
      for (uint32_t c = 0; c < comps; ++c)
        put(i, c, base + i * stride + c * csize);
  }
  if (a.sparse.isSparse) {
    const auto& s = a.sparse;
    const uint32_t isize = componentSize(s.indices.componentType);
    const uint8_t* indices =
      viewBytes(ctx, model, s.indices.bufferView, uint64_t(s.indices.byteOffset), uint64_t(s.count) * isize, path);
    const uint8_t* values =
      viewBytes(ctx, model, s.values.bufferView, uint64_t(s.values.byteOffset), uint64_t(s.count) * element, path);
    for (size_t j = 0; j < size_t(s.count); ++j) {
      const uint32_t i = decodeUint(indices + j * isize, s.indices.componentType);
      if (i >= a.count)
        ctx.fail(at(at(path, "sparse"), "indices"), cat("sparse index ", i, " (entry ", j, ") is not below the count ", a.count));
      for (uint32_t c = 0; c < comps; ++c)
        put(i, c, values + j * element + c * csize);
    }
  }
}

}  // namespace

uint32_t componentSize(int componentType)
{
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

uint32_t componentCount(int type)
{
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

uint64_t elementSize(int componentType, int type)
{
  const uint64_t c = componentSize(componentType);
  // Matrix columns start on 4-byte boundaries (spec 3.6.2.4): MAT2/MAT3 of bytes, MAT3 of shorts.
  if (type == TINYGLTF_TYPE_MAT2 && c == 1) return 8;
  if (type == TINYGLTF_TYPE_MAT3 && c == 1) return 12;
  if (type == TINYGLTF_TYPE_MAT3 && c == 2) return 24;
  return c * componentCount(type);
}

uint64_t lastElementSize(int componentType, int type)
{
  // The padding after a matrix's last column is not data: a MAT2 of bytes is 2 + 2 (pad) + 2.
  const uint64_t c = componentSize(componentType);
  if (type == TINYGLTF_TYPE_MAT2 && c == 1) return 6;
  if (type == TINYGLTF_TYPE_MAT3 && c == 1) return 11;
  if (type == TINYGLTF_TYPE_MAT3 && c == 2) return 22;
  return elementSize(componentType, type);
}

void readAccessorFloats(const Context& ctx, const tinygltf::Model& model, int accessor, const std::string& path, float* out,
                        uint32_t stride)
{
  const tinygltf::Accessor& a = model.accessors.at(size_t(accessor));
  const uint32_t comps = componentCount(a.type);
  if (a.count == 0) return;
  tinygltf::Accessor rest = a;  // what is left for the decoder below
  if (a.bufferView < 0) {       // no bufferView: zeros (then sparse values)
    for (size_t i = 0; i < a.count; ++i)
      std::fill_n(out + i * stride, comps, 0.0f);
  } else if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
    // Floats (no padding at any type) are copied as they are (the common case, and most of a large scene's bytes).
    const tinygltf::BufferView& v = model.bufferViews.at(size_t(a.bufferView));
    const uint64_t element = comps * sizeof(float), from = v.byteStride ? v.byteStride : element;
    const uint8_t* base = viewBytes(ctx, model, a.bufferView, a.byteOffset, from * (a.count - 1) + element, path);
    if (from == element && stride == comps)
      std::memcpy(out, base, a.count * element);
    else
      for (size_t i = 0; i < a.count; ++i)
        std::memcpy(out + i * stride, base + i * from, element);
    rest.bufferView = -1;
  }
  forEachComponent(ctx, model, rest, path, [&](size_t i, uint32_t c, const uint8_t* p) {
    out[i * stride + c] = decodeFloat(p, a.componentType, a.normalized);
  });
}

std::vector<float> readAccessorFloats(const Context& ctx, const tinygltf::Model& model, int accessor, const std::string& path)
{
  const tinygltf::Accessor& a = model.accessors.at(size_t(accessor));
  const uint32_t comps = componentCount(a.type);
  std::vector<float> out(a.count * comps);
  readAccessorFloats(ctx, model, accessor, path, out.data(), comps);
  return out;
}

void readAccessorIndices(const Context& ctx, const tinygltf::Model& model, int accessor, const std::string& path, uint32_t* out)
{
  const tinygltf::Accessor& a = model.accessors.at(size_t(accessor));
  if (a.count == 0) return;
  tinygltf::Accessor rest = a;
  if (a.bufferView < 0) {
    std::fill_n(out, a.count, 0u);
  } else if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
    const tinygltf::BufferView& v = model.bufferViews.at(size_t(a.bufferView));
    const uint64_t from = v.byteStride ? v.byteStride : sizeof(uint32_t);
    const uint8_t* base = viewBytes(ctx, model, a.bufferView, a.byteOffset, from * (a.count - 1) + sizeof(uint32_t), path);
    if (from == sizeof(uint32_t))
      std::memcpy(out, base, a.count * sizeof(uint32_t));
    else
      for (size_t i = 0; i < a.count; ++i)
        std::memcpy(out + i, base + i * from, sizeof(uint32_t));
    rest.bufferView = -1;
  }
  forEachComponent(ctx, model, rest, path,
                   [&](size_t i, uint32_t, const uint8_t* p) { out[i] = decodeUint(p, a.componentType); });
}

}  // namespace shadelab::gltf
