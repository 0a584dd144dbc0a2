// The AOV layers (--aov, render/aov.h) of both renderers hold the analytic values of test scenes:
// a plane's depth, position, normal, albedo and uv, a sphere's normals; the ids are unfiltered at
// anti-aliased edges; the non-finite layer marks the counted pixels; and the EXR carries them under
// their documented names and types.
#include <cmath>
#include <filesystem>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "error.h"
#include "image/exr.h"
#include "render/aov.h"
#include "render/raster.h"
#include "render/ray_tracer.h"
#include "scene/builtin.h"
#include "scene/meshes.h"
#include "testing/gpu_fixture.h"
#include "testing/temp_dir.h"

using namespace shadelab;

namespace {

constexpr uint32_t kW = 64, kH = 32;
constexpr AovSet kAll = ~0u >> 24;  // the eight layers

Camera orthoFront(float xmag = 2.0f, float ymag = 1.0f)
{
  Camera c;
  c.cameraToWorld = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, 5.0f));
  c.type = Camera::Type::Orthographic;
  c.xmag = xmag;
  c.ymag = ymag;
  c.znear = 0.1f;
  c.zfar = 10.0f;
  return c;
}

Light headOn()
{
  Light l;
  l.type = Light::Type::Directional;
  l.direction = glm::vec3(0.0f, 0.0f, -1.0f);
  l.intensity = 1.0f;
  return l;
}

// A 4 x 2 plane at z = 0 filling orthoFront's view; `split`: two planes of two materials side by side.
Scene planeScene(bool split = false)
{
  Scene s;
  s.name = "plane";
  for (glm::vec3 c : {glm::vec3(0.3f, 0.5f, 0.7f), glm::vec3(0.9f, 0.2f, 0.1f)}) {
    Material m;
    m.baseColor = glm::vec4(c, 1.0f);
    s.materials.push_back(m);
  }
  if (!split) {
    s.meshes.push_back(makePlane(4.0f, 2.0f, 1, 0));
    s.instances.push_back(Instance{.mesh = 0});
  } else {
    s.meshes.push_back(makePlane(3.0f, 2.2f, 1, 0));
    s.meshes.push_back(makePlane(3.0f, 2.2f, 1, 1));
    // The boundary at x = 0.03 falls inside a pixel column; both overlap the view's borders.
    s.instances.push_back(Instance{.mesh = 0, .transform = glm::translate(glm::mat4(1.0f), glm::vec3(-1.47f, 0.0f, 0.0f))});
    s.instances.push_back(Instance{.mesh = 1, .transform = glm::translate(glm::mat4(1.0f), glm::vec3(1.53f, 0.0f, 0.0f))});
  }
  s.lights.push_back(headOn());
  return s;
}

glm::vec2 worldAt(uint32_t x, uint32_t y, float xmag = 2.0f, float ymag = 1.0f)
{
  return {-xmag + (float(x) + 0.5f) / float(kW) * 2.0f * xmag, ymag - (float(y) + 0.5f) / float(kH) * 2.0f * ymag};
}

class Aovs : public shadelab::testing::GpuTestWithParam<const char*> {
protected:
  bool ray() const { return std::string(GetParam()) == "ray"; }
  RenderedImage render(const Scene& scene, const Camera& camera, uint32_t spp = 1,
                       const BrdfModel& model = resolveModel("lambert"))
  {
    if (ray()) {
      RayTracer t(ctx());
      t.setScene(scene, model, instanceParams(scene, model));
      return t.render(camera, RayRenderOptions{.width = kW, .height = kH, .samplesPerPixel = spp, .aovs = kAll});
    }
    RasterRenderer r(ctx());
    r.setScene(scene, model, instanceParams(scene, model));
    return r.render(camera, RenderOptions{.width = kW, .height = kH, .samplesPerPixel = spp, .aovs = kAll});
  }
};

}  // namespace

TEST(AovList, NamesParseAndBadListsAreUsageErrors)
{
  EXPECT_EQ(parseAovList("depth"), uint32_t(Aov::Depth));
  EXPECT_EQ(parseAovList("uv,instance,nonfinite"), uint32_t(Aov::Uv) | uint32_t(Aov::Instance) | uint32_t(Aov::NonFinite));
  EXPECT_EQ(parseAovList("depth,position,normal,albedo,uv,instance,material,nonfinite"), kAll);
  for (const char* bad : {"", "depth,", "Depth", "zdepth", "depth,depth", "normal,uv,normal"})
    EXPECT_THROW(parseAovList(bad), UsageError) << bad;
  try {
    parseAovList("depth,depth");
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("'depth' is named twice"), std::string::npos) << e.what();
  }
}

TEST_P(Aovs, APlaneHoldsItsDepthPositionNormalAlbedoUvAndIds)
{
  const RenderedImage img = render(planeScene(), orthoFront());
  const AovImage& a = img.aovs;
  ASSERT_EQ(a.positionDepth.size(), size_t(kW) * kH);
  for (uint32_t y = 0; y < kH; ++y) {
    for (uint32_t x = 0; x < kW; ++x) {
      const size_t i = size_t(y) * kW + x;
      const glm::vec2 p = worldAt(x, y);
      const std::string at = std::to_string(x) + "," + std::to_string(y);
      EXPECT_NEAR(a.positionDepth[i].x, p.x, 1e-5f) << at;
      EXPECT_NEAR(a.positionDepth[i].y, p.y, 1e-5f) << at;
      EXPECT_NEAR(a.positionDepth[i].z, 0.0f, 1e-5f) << at;
      EXPECT_NEAR(a.positionDepth[i].w, 5.0f, 1e-5f) << at;
      EXPECT_NEAR(glm::distance(glm::vec3(a.normalU[i]), glm::vec3(0, 0, 1)), 0.0f, 1e-6f) << at;
      EXPECT_NEAR(glm::distance(glm::vec3(a.albedoV[i]), glm::vec3(0.3f, 0.5f, 0.7f)), 0.0f, 1e-6f) << at;
      EXPECT_NEAR(a.normalU[i].w, p.x / 4.0f + 0.5f, 1e-5f) << at;  // makePlane's u
      EXPECT_NEAR(a.albedoV[i].w, 0.5f - p.y / 2.0f, 1e-5f) << at;  // and v
      EXPECT_EQ(a.ids[i], glm::uvec2(1u, 1u)) << at;
      EXPECT_EQ(a.nonFinite[i], 0.0f) << at;
    }
  }
}

TEST_P(Aovs, ASphereHoldsItsAnalyticNormals)
{
  // A unit sphere filling the middle of a 4 x 2 orthographic view: the normal at (x, y) is
  // (x, y, sqrt(1 - x^2 - y^2)). The ray tracer's sphere is exact; the raster one has 512 rings.
  Scene s;
  s.name = "sphere";
  s.materials.push_back(Material{});
  s.meshes.push_back(makeSphere(1.0f, ray() ? 16u : 512u, 0));
  s.instances.push_back(Instance{.mesh = 0});
  s.lights.push_back(headOn());
  const RenderedImage img = render(s, orthoFront());
  const float tolerance = ray() ? 1e-5f : 2e-4f;
  uint32_t inside = 0;
  for (uint32_t y = 0; y < kH; ++y) {
    for (uint32_t x = 0; x < kW; ++x) {
      const glm::vec2 p = worldAt(x, y);
      const float r2 = glm::dot(p, p);
      const size_t i = size_t(y) * kW + x;
      if (r2 > 0.9f) {
        if (r2 > 1.1f) EXPECT_EQ(img.aovs.ids[i], glm::uvec2(0u)) << x << "," << y;
        continue;
      }
      ++inside;
      const glm::vec3 want(p, std::sqrt(1.0f - r2));
      EXPECT_LT(glm::distance(glm::vec3(img.aovs.normalU[i]), want), tolerance) << x << "," << y;
      EXPECT_NEAR(img.aovs.positionDepth[i].w, 5.0f - want.z, 10.0f * tolerance) << x << "," << y;
    }
  }
  EXPECT_GT(inside, 300u);
}

TEST_P(Aovs, IdsAreNotFilteredAtAntiAliasedEdges)
{
  const RenderedImage img = render(planeScene(true), orthoFront(), 16);
  uint32_t edge = 0;
  for (uint32_t y = 0; y < kH; ++y) {
    for (uint32_t x = 0; x < kW; ++x) {
      const size_t i = size_t(y) * kW + x;
      const glm::uvec2 id = img.aovs.ids[i];
      ASSERT_TRUE(id == glm::uvec2(1u, 1u) || id == glm::uvec2(2u, 2u)) << x << "," << y << ": " << id.x << " " << id.y;
      // The albedo is filtered: the boundary column mixes the two materials.
      const float r = img.aovs.albedoV[i].r;
      if (r > 0.35f && r < 0.85f) ++edge;
    }
  }
  EXPECT_GE(edge, kH) << "the boundary's pixels are a mix of both albedos";
}

TEST_P(Aovs, NonFiniteLayerMarksTheCountedPixels)
{
  const BrdfModel nan = parseBrdf(
    "analytic\n::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return N.x > 0.3 ? vec3(0.0 / 0.0) : "
    "vec3(0.2); }\n::end shader\n",
    "nan.brdf", "nan");
  Scene scene = makeDefaultScene({.tessellation = 16});
  const RenderedImage img = render(scene, scene.cameras[0], 1, nan);
  double marked = 0.0;
  for (float v : img.aovs.nonFinite) {
    ASSERT_TRUE(v == 0.0f || v == 1.0f);
    marked += v;
  }
  EXPECT_GT(img.nonFiniteCount, 20u);
  EXPECT_EQ(marked, double(img.nonFiniteCount));
}

INSTANTIATE_TEST_SUITE_P(BothRenderers, Aovs, ::testing::Values("raster", "ray"));

// The EXR holds the layers under their documented names: floats in the file's type, the ids as
// UINT, and OpenEXR reads them back.
namespace {
class AovExr : public shadelab::testing::TempDirTest {
protected:
  AovExr() : TempDirTest("aov-exr") {}
};
}  // namespace

TEST_F(AovExr, LayersHaveTheirNamesAndTypes)
{
  AovImage a;
  a.width = 3;
  a.height = 2;
  for (uint32_t i = 0; i < 6; ++i) {
    a.positionDepth.emplace_back(float(i), 2.0f * float(i), 3.0f, 10.0f + float(i));
    a.normalU.emplace_back(0.0f, 0.0f, 1.0f, 0.25f * float(i));
    a.albedoV.emplace_back(0.5f, 0.25f, 0.125f, 0.5f);
    a.ids.emplace_back(i + 1u, 70000u + i);
    a.nonFinite.push_back(i == 4 ? 1.0f : 0.0f);
  }
  const std::vector<float> rgba(6 * 4, 0.5f);
  const auto file = path("aov.exr");
  writeExr(file, {ExrLayer{"", 3, 2, rgba.data()}}, ExrPixelType::Half, {}, ExrCompression::Zip, aovChannels(a, kAll));
  const ExrImage img = readExr(file);
  using T = ExrImage::ChannelType;
  const std::pair<const char*, T> expected[] = {{"Depth.Z", T::Half},       {"Position.X", T::Half},    {"Position.Y", T::Half},
                                                {"Position.Z", T::Half},    {"Normal.X", T::Half},      {"Normal.Y", T::Half},
                                                {"Normal.Z", T::Half},      {"Albedo.R", T::Half},      {"Albedo.G", T::Half},
                                                {"Albedo.B", T::Half},      {"UV.U", T::Half},          {"UV.V", T::Half},
                                                {"InstanceId.id", T::Uint}, {"MaterialId.id", T::Uint}, {"NonFinite.Y", T::Half}};
  for (const auto& [name, type] : expected) {
    ASSERT_TRUE(img.channelTypes.contains(name)) << name;
    EXPECT_EQ(img.channelTypes.at(name), type) << name;
  }
  EXPECT_EQ(img.channelTypes.size(), std::size(expected) + 4);  // and R, G, B, A
  EXPECT_EQ(img.layers.size(), 1u) << "the AOV layers are not RGBA layers";
  for (uint32_t i = 0; i < 6; ++i) {
    EXPECT_EQ(img.channels.at("Depth.Z")[i], 10.0f + float(i));
    EXPECT_EQ(img.channels.at("Position.Y")[i], 2.0f * float(i));
    EXPECT_EQ(img.channels.at("UV.U")[i], 0.25f * float(i));
    EXPECT_EQ(img.channels.at("InstanceId.id")[i], float(i + 1));
    EXPECT_EQ(img.channels.at("MaterialId.id")[i], float(70000 + i));
    EXPECT_EQ(img.channels.at("NonFinite.Y")[i], i == 4 ? 1.0f : 0.0f);
  }
  // Only the layers asked for.
  writeExr(file, {ExrLayer{"", 3, 2, rgba.data()}}, ExrPixelType::Float, {}, ExrCompression::Zip,
           aovChannels(a, uint32_t(Aov::Uv)));
  const ExrImage uv = readExr(file);
  EXPECT_EQ(uv.channelTypes.size(), 6u);
  EXPECT_EQ(uv.channelTypes.at("UV.V"), T::Float);
}
