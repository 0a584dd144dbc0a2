// Per-draw data of the raster pipelines: each draw's instance and parameter set (dynamic uniform
// buffers), the lights (a uniform buffer of SL_MAX_LIGHTS) and the specialisation constants (the
// light count, each parameter's {map} tag or MAP_PER_INSTANCE where instances differ).
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "common/shared_layout.h"
#include "error.h"
#include "render/gpu_scene.h"
#include "render/raster.h"
#include "scene/meshes.h"
#include "testing/gpu_fixture.h"

using namespace shadelab;

namespace {

constexpr float kPi = 3.14159265358979f;
constexpr uint32_t kW = 32, kH = 16;

Camera orthoFront()
{
  Camera c;
  c.cameraToWorld = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, 5.0f));
  c.type = Camera::Type::Orthographic;
  c.xmag = 2.0f;
  c.ymag = 1.0f;
  c.znear = 0.1f;
  c.zfar = 10.0f;
  return c;
}

Light directionalFromFront(float irradiance)
{
  Light l;
  l.type = Light::Type::Directional;
  l.direction = glm::vec3(0.0f, 0.0f, -1.0f);
  l.intensity = irradiance;
  return l;
}

// Two 2x2 squares side by side (left: material 0, right: material 1) filling a 4x2 orthographic
// view, lit head-on.
Scene twoSquares(glm::vec3 left, glm::vec3 right, uint32_t lights = 1)
{
  Scene s;
  s.name = "two squares";
  for (glm::vec3 c : {left, right}) {
    Material m;
    m.baseColor = glm::vec4(c, 1.0f);
    m.roughness = 0.5f;
    s.materials.push_back(m);
  }
  s.meshes.push_back(makePlane(2.0f, 2.0f, 1, 0));
  s.meshes.push_back(makePlane(2.0f, 2.0f, 1, 1));
  s.instances.push_back(Instance{.mesh = 0, .transform = glm::translate(glm::mat4(1.0f), glm::vec3(-1.0f, 0.0f, 0.0f))});
  s.instances.push_back(Instance{.mesh = 1, .transform = glm::translate(glm::mat4(1.0f), glm::vec3(1.0f, 0.0f, 0.0f))});
  for (uint32_t i = 0; i < lights; ++i)
    s.lights.push_back(directionalFromFront(1.0f / float(lights)));
  return s;
}

class DrawData : public shadelab::testing::GpuTest {
protected:
  RenderedImage render(RasterRenderer& r, Shading shading = Shading::Phong)
  {
    return r.render(orthoFront(), RenderOptions{.width = kW, .height = kH, .shading = shading});
  }
  // Lambert, k_d mapped from the base colour: radiance = base / pi * irradiance.
  static void expectNear(glm::vec4 got, glm::vec3 want, const char* what)
  {
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(got[c], want[c], 1e-5f) << what << " channel " << c;
  }
};

// Each draw sees its own instance and parameter set, at all three shading frequencies.
TEST_F(DrawData, EachDrawReadsItsOwnInstanceAndParameters)
{
  const Scene scene = twoSquares({0.2f, 0.4f, 0.6f}, {0.9f, 0.1f, 0.3f});
  const BrdfModel model = resolveModel("lambert");
  RasterRenderer r(ctx());
  r.setScene(scene, model, instanceParams(scene, model));
  for (Shading s : {Shading::Flat, Shading::Gouraud, Shading::Phong}) {
    const RenderedImage img = render(r, s);
    expectNear(img.at(kW / 4, kH / 2), glm::vec3(0.2f, 0.4f, 0.6f) / kPi, "left");
    expectNear(img.at(3 * kW / 4, kH / 2), glm::vec3(0.9f, 0.1f, 0.3f) / kPi, "right");
    EXPECT_EQ(img.nonFiniteCount, 0u);
    EXPECT_FLOAT_EQ(img.at(kW / 4, kH / 2).a, 1.0f);
  }
}

// A parameter mapped on one instance and fixed on the other (as --sweep does) takes the
// per-instance path; the renderer rebuilds its pipelines when the tags change.
TEST_F(DrawData, TagsThatDifferBetweenInstancesAreReadPerInstance)
{
  const Scene scene = twoSquares({0.2f, 0.4f, 0.6f}, {0.9f, 0.1f, 0.3f});
  const BrdfModel model = resolveModel("lambert");
  RasterRenderer r(ctx());
  r.setScene(scene, model, instanceParams(scene, model));
  (void)render(r);
  std::vector<ParamValues> params = instanceParams(scene, model);
  params[1][0] = glm::vec4(0.5f, 0.25f, 0.125f, 0.0f);  // kd fixed on the right square
  r.setScene(scene, model, params);
  const RenderedImage img = render(r);
  expectNear(img.at(kW / 4, kH / 2), glm::vec3(0.2f, 0.4f, 0.6f) / kPi, "left (mapped)");
  expectNear(img.at(3 * kW / 4, kH / 2), glm::vec3(0.5f, 0.25f, 0.125f) / kPi, "right (fixed)");
}

// The light count is a specialisation constant: a new scene with more lights gets new pipelines
// and every light contributes; SL_MAX_LIGHTS lights work, one more is refused.
TEST_F(DrawData, LightCountUpToTheUniformBufferLimit)
{
  const BrdfModel model = resolveModel("lambert");
  RasterRenderer r(ctx());
  const glm::vec3 base(0.5f, 0.5f, 0.5f);
  for (uint32_t lights : {1u, 3u, 64u, uint32_t(SL_MAX_LIGHTS)}) {
    Scene scene = twoSquares(base, base, lights);
    for (uint32_t i = 0; i < lights; ++i)
      scene.lights[i].intensity = float(i + 1);  // sum: n (n + 1) / 2
    r.setScene(scene, model, instanceParams(scene, model));
    const RenderedImage img = render(r);
    const float irradiance = float(lights) * float(lights + 1) / 2.0f;
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(img.at(kW / 4, kH / 2)[c], base[c] / kPi * irradiance, 1e-5f * irradiance) << lights << " lights";
  }
  const Scene tooMany = twoSquares(base, base, SL_MAX_LIGHTS + 1);
  try {
    r.setScene(tooMany, model, instanceParams(tooMany, model));
    FAIL() << "a scene with " << SL_MAX_LIGHTS + 1 << " lights was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("at most " + std::to_string(SL_MAX_LIGHTS)), std::string::npos) << e.what();
  }
}

}  // namespace
