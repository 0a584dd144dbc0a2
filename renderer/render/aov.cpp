#include "render/aov.h"

#include "error.h"

namespace shadelab {

namespace {
constexpr Aov kAll[] = {Aov::Depth, Aov::Position, Aov::Normal,   Aov::Albedo,
                        Aov::Uv,    Aov::Instance, Aov::Material, Aov::NonFinite};
}

std::string_view aovName(Aov a)
{
  switch (a) {
    case Aov::Depth: return "depth";
    case Aov::Position: return "position";
    case Aov::Normal: return "normal";
    case Aov::Albedo: return "albedo";
    case Aov::Uv: return "uv";
    case Aov::Instance: return "instance";
    case Aov::Material: return "material";
    case Aov::NonFinite: return "nonfinite";
  }
  return "";
}

AovSet parseAovList(std::string_view list)
{
  AovSet set = 0;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    const std::string_view name = list.substr(start, comma - start);
    const Aov* found = nullptr;
    for (const Aov& a : kAll)
      if (aovName(a) == name) found = &a;
    if (!found) {
      std::string names;
      for (Aov a : kAll)
        names += (names.empty() ? "" : ", ") + std::string(aovName(a));
      throw UsageError("--aov " + std::string(list) + ": unknown layer '" + std::string(name) + "'; the layers are " + names);
    }
    if (has(set, *found)) throw UsageError("--aov " + std::string(list) + ": '" + std::string(name) + "' is named twice");
    set |= uint32_t(*found);
    start = comma + 1;
  }
  return set;
}

std::vector<ExrChannel> aovChannels(const AovImage& image, AovSet set)
{
  std::vector<ExrChannel> c;
  auto floats = [&](const std::vector<glm::vec4>& v, size_t k) { return &v.data()->x + k; };
  if (has(set, Aov::Depth)) c.push_back({"Depth.Z", floats(image.positionDepth, 3), nullptr, 4});
  if (has(set, Aov::Position))
    for (size_t k = 0; k < 3; ++k)
      c.push_back({std::string("Position.") + "XYZ"[k], floats(image.positionDepth, k), nullptr, 4});
  if (has(set, Aov::Normal))
    for (size_t k = 0; k < 3; ++k)
      c.push_back({std::string("Normal.") + "XYZ"[k], floats(image.normalU, k), nullptr, 4});
  if (has(set, Aov::Albedo))
    for (size_t k = 0; k < 3; ++k)
      c.push_back({std::string("Albedo.") + "RGB"[k], floats(image.albedoV, k), nullptr, 4});
  if (has(set, Aov::Uv)) {
    c.push_back({"UV.U", floats(image.normalU, 3), nullptr, 4});
    c.push_back({"UV.V", floats(image.albedoV, 3), nullptr, 4});
  }
  if (has(set, Aov::Instance)) c.push_back({"InstanceId.id", nullptr, &image.ids.data()->x, 2});
  if (has(set, Aov::Material)) c.push_back({"MaterialId.id", nullptr, &image.ids.data()->y, 2});
  if (has(set, Aov::NonFinite)) c.push_back({"NonFinite.Y", image.nonFinite.data(), nullptr, 1});
  return c;
}

}  // namespace shadelab
