// End-to-end render tests of glTF scenes: load with loadGltf, draw with RasterRenderer
// (validation on: any message fails the test) and check pixels against predictions.
//  - every Khronos sample of the corpus renders finite, plausible images;
//  - known pixel positions: Box, Triangle, TriangleWithoutIndices, Cameras;
//  - generated files: node hierarchy, each KHR_lights_punctual type against its formula (Lambert,
//    base colour 1, RGBA32F, 1e-3 relative), a nearest-filtered 2x2 PNG texture, alpha MASK;
//  - the CLI: --camera by index and name, a bad camera name; a 1M-triangle GLB at 1920x1080.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <regex>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>

#include <glm/gtc/matrix_transform.hpp>
#include <stb_image_write.h>

#include "brdf/model.h"
#include "error.h"
#include "image/exr.h"
#include "render/camera.h"
#include "render/raster.h"
#include "scene/builtin.h"
#include "scene/gltf.h"
#include "scene/gltf_internal.h"
#include "testing/corpus.h"
#include "testing/gltf_writer.h"
#include "testing/gpu_fixture.h"
#include "testing/run.h"

namespace shadelab {
namespace {

constexpr float kInvPi = 0.31830988618379067154f;
constexpr uint32_t W = 160, H = 120;

RenderedImage renderScene(const Context& ctx, const Scene& scene, const std::string& model, const Camera& camera,
                          uint32_t width = W, uint32_t height = H)
{
  const BrdfModel m = resolveModel(model);
  RasterRenderer r(ctx);
  r.setScene(scene, m, instanceParams(scene, m));
  return r.render(camera, RenderOptions{.width = width, .height = height});
}

bool covered(const RenderedImage& img, glm::ivec2 p)
{
  return p.x >= 0 && p.y >= 0 && p.x < int(img.width) && p.y < int(img.height) && img.at(uint32_t(p.x), uint32_t(p.y)).a > 0.5f;
}

// The pixel a world point lands on (Vulkan: pixel = (ndc * 0.5 + 0.5) * size, ndc.y down).
glm::ivec2 pixelOf(const CameraMatrices& cam, glm::vec3 world, uint32_t width, uint32_t height)
{
  const glm::vec4 clip = cam.worldToClip * glm::vec4(world, 1.0f);
  const glm::vec2 ndc = glm::vec2(clip) / clip.w;
  return glm::ivec2(glm::floor((ndc * 0.5f + 0.5f) * glm::vec2(float(width), float(height))));
}

// Where the centre of pixel (x, y) sees the plane z = 0.
glm::vec3 unprojectToPlaneZ0(const CameraMatrices& cam, uint32_t x, uint32_t y, uint32_t width, uint32_t height)
{
  const glm::dmat4 inv = glm::inverse(glm::dmat4(cam.worldToClip));
  const glm::dvec2 ndc = (glm::dvec2(x + 0.5, y + 0.5) / glm::dvec2(width, height)) * 2.0 - 1.0;
  const glm::dvec4 a = inv * glm::dvec4(ndc, 0.0, 1.0), b = inv * glm::dvec4(ndc, 0.5, 1.0);
  const glm::dvec3 pa = glm::dvec3(a) / a.w, pb = glm::dvec3(b) / b.w;
  const double t = pa.z / (pa.z - pb.z);
  return glm::vec3(pa + t * (pb - pa));
}

void expectFinite(const RenderedImage& img, const std::string& what)
{
  EXPECT_EQ(img.nonFiniteCount, 0u) << what;
  size_t bad = 0;
  for (float v : img.rgba)
    bad += std::isfinite(v) ? 0 : 1;
  EXPECT_EQ(bad, 0u) << what << ": non-finite channel values";
}

// ----------------------------------------------------------------------------------------------
// The corpus samples

class SceneRenderCorpus : public shadelab::testing::GpuTest {
protected:
  void SetUp() override
  {
    GpuTest::SetUp();
    const auto dir = shadelab::testing::corpusDir();
    if (!dir || !std::filesystem::is_directory(*dir / "gltf" / "samples"))
      GTEST_SKIP() << "the shared corpus (gltf/samples) is absent; set SHADELAB_CORPUS";
    samples_ = *dir / "gltf" / "samples";
  }
  // The CLI's defaults: the file's lights or the default rig, the first camera or defaultCameraFor.
  static Camera prepare(Scene& s, float aspect = float(W) / float(H))
  {
    if (s.lights.empty()) s.lights = defaultLightRig(s.worldBounds());
    return s.cameras.empty() ? defaultCameraFor(s.worldBounds(), aspect) : s.cameras[0];
  }
  std::filesystem::path samples_;
};

TEST_F(SceneRenderCorpus, EverySampleThatLoadsRendersFiniteAndPlausible)
{
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(samples_))
    if (e.path().extension() == ".gltf" || e.path().extension() == ".glb") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty());
  size_t rendered = 0;
  for (const auto& file : files) {
    SCOPED_TRACE(file.filename().string());
    Scene s;
    try {
      s = loadGltf(file);
    } catch (const Error& e) {
      // DirectionalLight.gltf is in the corpus without its DirectionalLight.bin: the loader must
      // say so (file name and the missing buffer); every other sample must load.
      const std::string message = e.what();
      EXPECT_EQ(file.filename().string(), "DirectionalLight.gltf") << "unexpected load error: " << message;
      EXPECT_NE(message.find("DirectionalLight.gltf"), std::string::npos) << message;
      EXPECT_NE(message.find("DirectionalLight.bin"), std::string::npos) << message;
      continue;
    }
    const Camera camera = prepare(s);
    const RenderedImage img = renderScene(ctx(), s, "ggx", camera);
    expectFinite(img, file.filename().string());
    size_t cover = 0, lit = 0;
    for (uint32_t y = 0; y < H; ++y)
      for (uint32_t x = 0; x < W; ++x) {
        const glm::vec4 c = img.at(x, y);
        cover += c.a > 0.5f;
        lit += (c.a > 0.5f && c.r + c.g + c.b > 1e-3f);
      }
    EXPECT_GT(cover, size_t(W * H / 100)) << "almost nothing covered";
    EXPECT_GT(lit, cover / 10) << "covered but unlit";
    ++rendered;
  }
  EXPECT_GE(rendered, files.size() - 1);
}

TEST_F(SceneRenderCorpus, BoxCentreCoveredCornersNot)
{
  Scene s = loadGltf(samples_ / "Box.gltf");
  const RenderedImage img = renderScene(ctx(), s, "ggx", prepare(s));
  EXPECT_TRUE(covered(img, {W / 2, H / 2}));
  for (glm::ivec2 p : {glm::ivec2(0, 0), glm::ivec2(W - 1, 0), glm::ivec2(0, H - 1), glm::ivec2(W - 1, H - 1)})
    EXPECT_FALSE(covered(img, p)) << p.x << "," << p.y;
  EXPECT_GT(glm::length(glm::vec3(img.at(W / 2, H / 2))), 1e-3f) << "centre unlit";
}

void checkTriangle(const Context& ctx, Scene s, const Camera& camera)
{
  ASSERT_EQ(s.instances.size(), 1u);
  const Mesh& mesh = s.meshes[s.instances[0].mesh];
  ASSERT_EQ(mesh.vertexCount(), 3u);  // (0,0,0), (1,0,0), (0,1,0) in both files
  glm::vec3 v[3];
  for (int i = 0; i < 3; ++i)
    v[i] = glm::vec3(s.instances[0].transform * glm::vec4(mesh.positions[size_t(i)], 1.0f));
  const RenderedImage img = renderScene(ctx, s, "ggx", camera);
  const CameraMatrices cam = cameraMatrices(camera, float(W) / float(H));
  const glm::vec3 inside = (v[0] + v[1] + v[2]) / 3.0f;
  const glm::vec3 outside = v[1] + v[2] - v[0];  // the parallelogram's far corner, beyond the hypotenuse
  const glm::vec3 outside2 = v[0] - 0.25f * (v[1] - v[0]) - 0.25f * (v[2] - v[0]);
  EXPECT_TRUE(covered(img, pixelOf(cam, inside, W, H)));
  EXPECT_FALSE(covered(img, pixelOf(cam, outside, W, H)));
  EXPECT_FALSE(covered(img, pixelOf(cam, outside2, W, H)));
  for (int i = 0; i < 3; ++i) {  // just inside each vertex
    const glm::vec3 p = glm::mix(v[i], inside, 0.15f);
    EXPECT_TRUE(covered(img, pixelOf(cam, p, W, H))) << "near vertex " << i;
  }
  expectFinite(img, "triangle");
}

TEST_F(SceneRenderCorpus, TrianglePixelsFromProjectedVertices)
{
  for (const char* name : {"Triangle.gltf", "TriangleWithoutIndices.gltf"}) {
    SCOPED_TRACE(name);
    Scene s = loadGltf(samples_ / name);
    const Camera camera = prepare(s);
    checkTriangle(ctx(), s, camera);
  }
}

TEST_F(SceneRenderCorpus, CamerasBothRenderAndSelectionChangesTheImage)
{
  Scene s = loadGltf(samples_ / "Cameras.gltf");
  ASSERT_EQ(s.cameras.size(), 2u);
  EXPECT_EQ(s.cameras[0].type, Camera::Type::Perspective);
  EXPECT_EQ(s.cameras[1].type, Camera::Type::Orthographic);
  prepare(s);
  RenderedImage img[2];
  for (int i = 0; i < 2; ++i) {
    img[i] = renderScene(ctx(), s, "ggx", s.cameras[size_t(i)]);
    expectFinite(img[i], "camera " + std::to_string(i));
    size_t cover = 0;
    for (uint32_t y = 0; y < H; ++y)
      for (uint32_t x = 0; x < W; ++x)
        cover += img[i].at(x, y).a > 0.5f;
    EXPECT_GT(cover, 100u) << "camera " << i;
  }
  size_t differing = 0;
  for (size_t k = 0; k < img[0].rgba.size(); ++k)
    differing += std::abs(img[0].rgba[k] - img[1].rgba[k]) > 1e-3f;
  EXPECT_GT(differing, 1000u) << "camera 0 and 1 give (nearly) the same image";
  // Cameras.gltf's cameras are unnamed; the loader names them after their nodes. Selecting the
  // second one by that name through the CLI gives the same image as selecting it by index.
  ASSERT_FALSE(s.cameras[1].name.empty());
  EXPECT_NE(s.cameras[0].name, s.cameras[1].name);
  const auto dir = shadelab::testing::freshTempDir("scene-render-cameras");
  auto cli = [&](const std::string& camera, const std::string& out) {
    const auto r =
      shadelab::testing::runShadelab("render " + (samples_ / "Cameras.gltf").string() + " -o " + (dir / out).string() +
                                     " -W 64 -H 48 --validate --exr-type float --camera '" + camera + "'");
    EXPECT_EQ(r.exitCode, 0) << r.out << r.err;
    return readExr(dir / out).layers.at("");
  };
  const auto byIndex = cli("1", "index.exr"), byName = cli(s.cameras[1].name, "name.exr"), first = cli("0", "first.exr");
  EXPECT_TRUE(byIndex == byName) << "--camera '" << s.cameras[1].name << "' differs from --camera 1";
  EXPECT_FALSE(byIndex == first) << "--camera 1 and --camera 0 give the same image";
  std::filesystem::remove_all(dir);
}

// ----------------------------------------------------------------------------------------------
// Generated files

using shadelab::testing::GltfStorage;
using shadelab::testing::GltfWriter;

// A quad in the z = 0 plane facing +z, [-h, h]^2, with normals and UVs (glTF: v = 0 at the top).
int addQuad(GltfWriter& w, float h, int material)
{
  const std::vector<glm::vec3> pos = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
  const std::vector<glm::vec3> nrm(4, glm::vec3(0, 0, 1));
  const std::vector<glm::vec2> uv = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
  const int p = w.addPositions(pos);
  const int n = w.addAccessor(w.addView(nrm), 5126, 4, "VEC3");
  const int t = w.addAccessor(w.addView(uv), 5126, 4, "VEC2");
  const int i = w.addIndices({0, 1, 2, 0, 2, 3}, 5123);
  return w.addMesh({{"attributes", {{"POSITION", p}, {"NORMAL", n}, {"TEXCOORD_0", t}}}, {"indices", i}, {"material", material}});
}

// White Lambertian: base colour 1, metallic 0 (glTF's default metallic is 1).
nlohmann::json whiteMaterial()
{
  return {{"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 1}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}};
}

class SceneRenderGenerated : public shadelab::testing::GpuTest {
protected:
  void SetUp() override
  {
    GpuTest::SetUp();
    dir_ = shadelab::testing::freshTempDir("scene-render");
  }
  void TearDown() override
  {
    std::filesystem::remove_all(dir_);
    GpuTest::TearDown();
  }
  Scene writeAndLoad(const GltfWriter& w, const std::string& stem) { return loadGltf(w.write(dir_, stem, GltfStorage::DataUri)); }
  std::filesystem::path dir_;
};

// Orthographic, 5 m above the origin looking down -z: 4 m x 3 m of the plane at 160x120.
Camera topCamera()
{
  Camera c;
  c.type = Camera::Type::Orthographic;
  c.cameraToWorld = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 5));
  c.ymag = 1.5f;
  c.xmag = 2.0f;
  c.znear = 0.1f;
  c.zfar = 20.0f;
  return c;
}

TEST_F(SceneRenderGenerated, HierarchyPlacesTheChildOnThePredictedPixel)
{
  GltfWriter w;
  w.doc["materials"] = {whiteMaterial()};
  const int quad = addQuad(w, 0.5f, 0);  // scaled by 0.5: [-0.25, 0.25]^2 around the child's origin
  const int child = w.addNode({{"translation", {0, 0.5, 0}}, {"scale", {0.5, 0.5, 0.5}}, {"mesh", quad}});
  const int parent = w.addNode({{"translation", {1, 0, 0}}, {"children", {child}}});
  w.setScene({parent});
  Scene s = writeAndLoad(w, "hierarchy");
  s.lights = defaultLightRig(s.worldBounds());
  Camera camera;
  camera.cameraToWorld = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 5));
  camera.yfov = 0.8f;
  const RenderedImage img = renderScene(ctx(), s, "lambert", camera);
  const CameraMatrices cam = cameraMatrices(camera, float(W) / float(H));
  const glm::vec3 centre(1.0f, 0.5f, 0.0f);  // parent (1,0,0) + child (0,0.5,0)
  EXPECT_TRUE(covered(img, pixelOf(cam, centre, W, H)));
  for (glm::vec3 d : {glm::vec3(0.2f, 0, 0), glm::vec3(-0.2f, 0, 0), glm::vec3(0, 0.2f, 0), glm::vec3(0, -0.2f, 0)})
    EXPECT_TRUE(covered(img, pixelOf(cam, centre + d, W, H))) << "inside at offset " << d.x << "," << d.y;
  for (glm::vec3 d : {glm::vec3(0.3f, 0, 0), glm::vec3(-0.3f, 0, 0), glm::vec3(0, 0.3f, 0), glm::vec3(0, -0.3f, 0)})
    EXPECT_FALSE(covered(img, pixelOf(cam, centre + d, W, H))) << "outside (scale ignored?) at offset " << d.x << "," << d.y;
  EXPECT_FALSE(covered(img, pixelOf(cam, glm::vec3(0, 0.5f, 0), W, H))) << "parent translation ignored?";
  EXPECT_FALSE(covered(img, pixelOf(cam, glm::vec3(1, 0, 0), W, H))) << "child translation ignored?";
}

// A white plane [-3, 3]^2 at z = 0 lit by the given light node(s), rendered with Lambert from above;
// every pixel is compared with expected(P) at the point it sees: |got - exp| <= 1e-3 exp + 1e-6 peak.
struct LightCase {
  Scene scene;
  RenderedImage img;
  CameraMatrices cam;
};

class LightFalloff : public SceneRenderGenerated {
protected:
  LightCase renderLit(const nlohmann::json& light, const nlohmann::json& lightNode, const std::string& stem)
  {
    GltfWriter w;
    w.doc["materials"] = nlohmann::json::array({whiteMaterial()});
    w.doc["extensionsUsed"] = {"KHR_lights_punctual"};
    w.doc["extensions"]["KHR_lights_punctual"]["lights"] = nlohmann::json::array({light});
    nlohmann::json node = lightNode;
    node["extensions"] = {{"KHR_lights_punctual", {{"light", 0}}}};
    const int plane = w.addNode({{"mesh", addQuad(w, 3.0f, 0)}});
    w.setScene({plane, w.addNode(node)});
    LightCase c;
    c.scene = writeAndLoad(w, stem);
    EXPECT_EQ(c.scene.lights.size(), 1u);
    c.img = renderScene(ctx(), c.scene, "lambert", topCamera());
    c.cam = cameraMatrices(topCamera(), float(W) / float(H));
    expectFinite(c.img, stem);
    return c;
  }
  glm::vec3 at(const LightCase& c, uint32_t x, uint32_t y) const { return unprojectToPlaneZ0(c.cam, x, y, W, H); }
  // Every pixel; returns the number compared outside the tolerance (and reports the worst).
  void compareAll(const LightCase& c, const std::function<float(glm::vec3)>& expected, float peak,
                  glm::vec3 color = glm::vec3(1.0f))
  {
    size_t bad = 0;
    double worst = 0.0;
    uint32_t wx = 0, wy = 0;
    float wgot = 0, wexp = 0;
    for (uint32_t y = 0; y < H; ++y)
      for (uint32_t x = 0; x < W; ++x) {
        const glm::vec4 got = c.img.at(x, y);
        ASSERT_GT(got.a, 0.5f) << "plane not covered at " << x << "," << y;
        for (int k = 0; k < 3; ++k) {
          const float e = expected(at(c, x, y)) * color[k];
          const double err = std::abs(double(got[k]) - e), tol = 1e-3 * e + 1e-6 * peak;
          if (err > tol) ++bad;
          if (err / tol > worst) {
            worst = err / tol;
            wx = x, wy = y, wgot = got[k], wexp = e;
          }
        }
      }
    EXPECT_EQ(bad, 0u) << "worst at pixel " << wx << "," << wy << ": got " << wgot << ", expected " << wexp;
  }
  static void expectRel(float got, float expected, const std::string& what)
  {
    EXPECT_NEAR(got, expected, 1e-3f * std::abs(expected) + 1e-7f) << what;
  }
};

TEST_F(LightFalloff, PointLightInverseSquareAndCosine)
{
  constexpr float I = 5.0f, h = 1.0f;
  const glm::vec3 under = unprojectToPlaneZ0(cameraMatrices(topCamera(), float(W) / float(H)), W / 2, H / 2, W, H);
  const glm::vec3 light(under.x, under.y, h);  // straight above pixel (80, 60)'s centre
  const LightCase c = renderLit({{"type", "point"}, {"intensity", I}, {"color", {1, 1, 1}}},
                                {{"translation", {light.x, light.y, light.z}}}, "point");
  auto expected = [&](glm::vec3 P) {
    const glm::vec3 d = light - P;
    const float d2 = glm::dot(d, d), cosTheta = d.z / std::sqrt(d2);
    return kInvPi * I * cosTheta / d2;
  };
  expectRel(c.img.at(W / 2, H / 2).r, kInvPi * I / (h * h), "under the light: (1/pi) I / h^2");
  const glm::vec3 P = at(c, 130, 20);
  const float d = glm::length(light - P);
  expectRel(c.img.at(130, 20).g, kInvPi * I * (h / d) / (d * d), "offset pixel: (1/pi) I cos / d^2");
  compareAll(c, expected, kInvPi * I);
}

TEST_F(LightFalloff, PointLightRangeWindow)
{
  constexpr float I = 3.0f, h = 1.0f, range = 1.6f;
  const glm::vec3 under = unprojectToPlaneZ0(cameraMatrices(topCamera(), float(W) / float(H)), W / 2, H / 2, W, H);
  const glm::vec3 light(under.x, under.y, h);
  const LightCase c =
    renderLit({{"type", "point"}, {"intensity", I}, {"range", range}}, {{"translation", {light.x, light.y, light.z}}}, "range");
  auto expected = [&](glm::vec3 P) {
    const glm::vec3 dv = light - P;
    const float d2 = glm::dot(dv, dv), d = std::sqrt(d2);
    const float window = std::pow(std::clamp(1.0f - std::pow(d / range, 4.0f), 0.0f, 1.0f), 2.0f);
    return kInvPi * I * (dv.z / d) * window / d2;
  };
  const float wUnder = std::pow(1.0f - std::pow(h / range, 4.0f), 2.0f);
  expectRel(c.img.at(W / 2, H / 2).r, kInvPi * I * wUnder / (h * h), "under the light, windowed");
  EXPECT_EQ(c.img.at(0, 0).r, 0.0f) << "beyond the range";  // d > sqrt(2^2 + 1.5^2 + 1) > 1.6
  compareAll(c, expected, kInvPi * I);
}

TEST_F(LightFalloff, SpotLightConeRamp)
{
  constexpr float I = 8.0f, h = 1.0f, inner = 0.3f, outer = 0.6f;
  const glm::vec3 under = unprojectToPlaneZ0(cameraMatrices(topCamera(), float(W) / float(H)), W / 2, H / 2, W, H);
  const glm::vec3 light(under.x, under.y, h);  // no rotation: the spot points down -z
  const LightCase c =
    renderLit({{"type", "spot"}, {"intensity", I}, {"spot", {{"innerConeAngle", inner}, {"outerConeAngle", outer}}}},
              {{"translation", {light.x, light.y, light.z}}}, "spot");
  const float cosI = std::cos(inner), cosO = std::cos(outer);
  auto expected = [&](glm::vec3 P) {
    const glm::vec3 dv = light - P;
    const float d2 = glm::dot(dv, dv), cd = dv.z / std::sqrt(d2);  // cos of the angle to the axis = N.L
    const float t = std::clamp((cd - cosO) / (cosI - cosO), 0.0f, 1.0f);
    return kInvPi * I * t * t * cd / d2;
  };
  // Along +x from the pixel under the light: inside the inner cone full, between the smooth ramp
  // squared, outside the outer cone zero.
  int inside = 0, between = 0, outsideN = 0;
  for (uint32_t x = W / 2; x < W; ++x) {
    const glm::vec3 P = at(c, x, H / 2);
    const float angle = std::atan(glm::length(glm::vec2(P - light)) / h);
    const float got = c.img.at(x, H / 2).r, d2 = glm::dot(light - P, light - P), cd = std::cos(angle);
    if (angle < inner - 0.01f) {
      expectRel(got, kInvPi * I * cd / d2, "inside the inner cone at x=" + std::to_string(x));
      ++inside;
    } else if (angle > outer + 0.01f) {
      EXPECT_EQ(got, 0.0f) << "outside the outer cone at x=" << x;
      ++outsideN;
    } else if (angle > inner + 0.01f && angle < outer - 0.01f) {
      const float t = (cd - cosO) / (cosI - cosO);
      expectRel(got, kInvPi * I * t * t * cd / d2, "in the ramp at x=" + std::to_string(x));
      ++between;
    }
  }
  EXPECT_GT(inside, 3);
  EXPECT_GT(between, 3);
  EXPECT_GT(outsideN, 3);
  compareAll(c, expected, kInvPi * I);
}

TEST_F(LightFalloff, DirectionalLightCosine)
{
  constexpr float E = 2.5f, theta = 0.7f;
  // Rotated about x by theta the light travels along (0, sin, -cos): N.L = cos(theta).
  const LightCase c = renderLit({{"type", "directional"}, {"intensity", E}, {"color", {1.0, 0.5, 0.25}}},
                                {{"rotation", {std::sin(theta / 2), 0, 0, std::cos(theta / 2)}}}, "sun");
  const glm::vec3 expected = glm::vec3(1.0f, 0.5f, 0.25f) * (kInvPi * E * std::cos(theta));
  for (glm::uvec2 p : {glm::uvec2(W / 2, H / 2), glm::uvec2(0, 0), glm::uvec2(W - 1, H - 1), glm::uvec2(17, 93)})
    for (int k = 0; k < 3; ++k)
      expectRel(c.img.at(p.x, p.y)[k], expected[k], "pixel " + std::to_string(p.x) + "," + std::to_string(p.y));
  compareAll(
    c, [&](glm::vec3) { return expected.r; }, expected.r, glm::vec3(1.0f, 0.5f, 0.25f));
}

// A 2x2 RGBA PNG in a data: URI.
std::string pngDataUri(const std::vector<uint8_t>& rgba, int w, int h)
{
  std::vector<uint8_t> png;
  stbi_write_png_to_func(
    [](void* ctx, void* data, int size) {
      auto* out = static_cast<std::vector<uint8_t>*>(ctx);
      out->insert(out->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
    },
    &png, w, h, 4, rgba.data(), w * 4);
  return gltf::base64DataUri(png, "image/png");
}

float srgbToLinear(uint8_t v)
{
  const float c = float(v) / 255.0f;
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

// A quad [-1, 1]^2 textured with `texels` (nearest), lit by a directional light straight down of
// E = pi so that Lambert's radiance is the base colour itself.
void texturedQuad(const std::vector<uint8_t>& texels, const std::string& alphaMode, GltfWriter& w)
{
  w.doc["images"] = {{{"uri", pngDataUri(texels, 2, 2)}}};
  w.doc["samplers"] = {{{"magFilter", 9728}, {"minFilter", 9728}, {"wrapS", 33071}, {"wrapT", 33071}}};
  w.doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
  nlohmann::json m = whiteMaterial();
  m["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
  m["alphaMode"] = alphaMode;
  w.doc["materials"] = nlohmann::json::array({m});
  w.doc["extensionsUsed"] = {"KHR_lights_punctual"};
  w.doc["extensions"]["KHR_lights_punctual"]["lights"] = {{{"type", "directional"}, {"intensity", M_PI}}};
  w.setScene(
    {w.addNode({{"mesh", addQuad(w, 1.0f, 0)}}), w.addNode({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}})});
}

// Pixel centres of the quad's four quadrants (top-left, top-right, bottom-left, bottom-right in the
// image) as seen by topCamera: x = +-0.5, y = +-0.5 in the world.
std::array<glm::ivec2, 4> quadrantPixels()
{
  const CameraMatrices cam = cameraMatrices(topCamera(), float(W) / float(H));
  return {pixelOf(cam, {-0.5f, 0.5f, 0}, W, H), pixelOf(cam, {0.5f, 0.5f, 0}, W, H), pixelOf(cam, {-0.5f, -0.5f, 0}, W, H),
          pixelOf(cam, {0.5f, -0.5f, 0}, W, H)};
}

TEST_F(SceneRenderGenerated, TexturedQuadShowsTheTexelsDecodedFromSrgb)
{
  // Texel rows top to bottom (glTF: v = 0 is the image's first row).
  const std::vector<uint8_t> texels = {255, 0, 0,   255, 0,   255, 0,  255,  //
                                       0,   0, 255, 255, 200, 100, 50, 255};
  GltfWriter w;
  texturedQuad(texels, "OPAQUE", w);
  const Scene s = writeAndLoad(w, "textured");
  ASSERT_EQ(s.textures.size(), 1u);
  const RenderedImage img = renderScene(ctx(), s, "lambert", topCamera());
  expectFinite(img, "textured");
  const auto px = quadrantPixels();
  for (int q = 0; q < 4; ++q) {
    const glm::vec4 got = img.at(uint32_t(px[size_t(q)].x), uint32_t(px[size_t(q)].y));
    EXPECT_GT(got.a, 0.5f);
    for (int k = 0; k < 3; ++k) {
      // Within half an 8-bit step of the sRGB value (the driver's sRGB decode is an approximation:
      // llvmpipe is 8.5e-4 off at 100/255), and within 0.2% + 1e-4 of the exact decode otherwise.
      const uint8_t t = texels[size_t(q) * 4 + size_t(k)];
      const float e = srgbToLinear(t);
      const float halfStep =
        0.5f * (srgbToLinear(uint8_t(std::min(255, t + 1))) - srgbToLinear(uint8_t(std::max(0, t - 1)))) * 0.5f;
      EXPECT_NEAR(got[k], e, std::max(2e-3f * e, halfStep) + 1e-4f) << "quadrant " << q << " channel " << k;
    }
  }
}

TEST_F(SceneRenderGenerated, AlphaMaskCutsOutPixels)
{
  // Alpha 255 top-left and bottom-right, 0 elsewhere (cutoff 0.5).
  const std::vector<uint8_t> texels = {255, 255, 255, 255, 255, 255, 255, 0,  //
                                       255, 255, 255, 0,   255, 255, 255, 255};
  for (const char* mode : {"MASK", "OPAQUE"}) {
    SCOPED_TRACE(mode);
    GltfWriter w;
    texturedQuad(texels, mode, w);
    const Scene s = writeAndLoad(w, std::string("mask-") + mode);
    const RenderedImage img = renderScene(ctx(), s, "lambert", topCamera());
    const auto px = quadrantPixels();
    const bool mask = std::string(mode) == "MASK";
    EXPECT_TRUE(covered(img, px[0]));
    EXPECT_EQ(covered(img, px[1]), !mask);
    EXPECT_EQ(covered(img, px[2]), !mask);
    EXPECT_TRUE(covered(img, px[3]));
    EXPECT_FALSE(covered(img, {0, 0})) << "outside the quad";
  }
}

// ----------------------------------------------------------------------------------------------
// Through the CLI

class SceneRenderCli : public ::testing::Test {
protected:
  void SetUp() override { dir_ = shadelab::testing::freshTempDir("scene-render-cli"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

// A unit quad at the origin seen by "front" (straight on) and "left" (2 m to the +x side, so the
// quad lands left of the image centre).
std::filesystem::path writeTwoCameraFile(const std::filesystem::path& dir)
{
  GltfWriter w;
  w.doc["materials"] = {whiteMaterial()};
  w.doc["cameras"] = {{{"type", "perspective"}, {"name", "front"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}},
                      {{"type", "perspective"}, {"name", "left"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}}};
  const int quad = w.addNode({{"mesh", addQuad(w, 0.5f, 0)}});
  const int front = w.addNode({{"camera", 0}, {"translation", {0, 0, 5}}});
  const int left = w.addNode({{"camera", 1}, {"translation", {2, 0, 5}}});
  w.setScene({quad, front, left});
  return w.write(dir, "cams", GltfStorage::DataUri);
}

TEST_F(SceneRenderCli, CameraByIndexAndName)
{
  const auto file = writeTwoCameraFile(dir_);
  auto render = [&](const std::string& camera, const std::string& out) {
    const auto r = shadelab::testing::runShadelab("render " + file.string() + " -o " + (dir_ / out).string() +
                                                  " -W 64 -H 48 --validate --exr-type float" + camera);
    EXPECT_EQ(r.exitCode, 0) << r.out << r.err;
    return readExr(dir_ / out);
  };
  const ExrImage first = render("", "default.exr"), byIndex = render(" --camera 1", "one.exr"),
                 byName = render(" --camera left", "left.exr"), zero = render(" --camera 0", "zero.exr");
  auto alpha = [](const ExrImage& e, uint32_t x, uint32_t y) { return e.layers.at("")[(size_t(y) * e.width + x) * 4 + 3]; };
  // The quad's centre: camera 0 at the image centre, camera 1 at x = 32 - f * 2/5 * 32/aspect px.
  const float f = 1.0f / std::tan(0.4f), aspect = 64.0f / 48.0f;
  const uint32_t x1 = uint32_t((-2.0f / 5.0f * f / aspect * 0.5f + 0.5f) * 64.0f);
  EXPECT_GT(alpha(first, 32, 24), 0.5f);
  EXPECT_GT(alpha(zero, 32, 24), 0.5f);
  EXPECT_LT(alpha(byIndex, 32, 24), 0.5f) << "--camera 1 rendered camera 0?";
  EXPECT_GT(alpha(byIndex, x1, 24), 0.5f);
  EXPECT_TRUE(byIndex.layers.at("") == byName.layers.at("")) << "--camera left differs from --camera 1";
  EXPECT_TRUE(first.layers.at("") == zero.layers.at(""));
}

TEST_F(SceneRenderCli, BadCameraNameExits2NamingTheCameras)
{
  const auto file = writeTwoCameraFile(dir_);
  for (const char* bad : {"nosuch", "2"}) {
    const auto r = shadelab::testing::runShadelab("render " + file.string() + " -o " + (dir_ / "x.exr").string() +
                                                  " -W 16 -H 16 --camera " + bad);
    EXPECT_EQ(r.exitCode, 2) << r.out << r.err;
    EXPECT_NE(r.err.find(bad), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("0 (front)"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("1 (left)"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir_ / "x.exr"));
  }
}

// A 1M-triangle GLB (the loader test's 708 x 708 grid) rendered at 1920x1080 through the CLI with -v;
// prints the CLI's phase timings, the wall time and the child's peak RSS.
TEST_F(SceneRenderCli, MillionTrianglesAt1080p)
{
  constexpr uint32_t n = 708, v = n + 1;
  std::filesystem::path file;
  {
    GltfWriter w;
    w.doc["materials"] = {whiteMaterial()};
    w.setScene({w.addNode({{"mesh", w.addRippleGrid(n, 0)}})});
    file = w.write(dir_, "big", GltfStorage::Glb);
  }
  const double mib = double(std::filesystem::file_size(file)) / 1048576.0;
  const auto out = dir_ / "big.exr";
  const auto start = std::chrono::steady_clock::now();
  const auto r =
    shadelab::testing::runShadelab("render " + file.string() + " -o " + out.string() + " -W 1920 -H 1080 --validate -v");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  rusage children{};
  getrusage(RUSAGE_CHILDREN, &children);  // the largest waited-for descendant: the shadelab process
  ASSERT_EQ(r.exitCode, 0) << r.out << r.err;
  std::string timings;
  for (size_t at = r.err.find("timings:"); at != std::string::npos;) {
    timings = r.err.substr(at, r.err.find('\n', at) - at);
    break;
  }
  std::printf(
    "  1M-triangle GLB (%u triangles, %u vertices, %.1f MiB) at 1920x1080 through the CLI: wall %.3f s, "
    "peak RSS %.1f MiB\n    %s\n    %s",
    n * n * 2, v * v, mib, wall, double(children.ru_maxrss) / 1024.0, timings.c_str(), r.out.c_str());
  // -v ends with what the process read (at least the file) and its peak memory (at least the
  // file's geometry once).
  std::smatch m;
  ASSERT_TRUE(std::regex_search(timings, m, std::regex(R"(read ([0-9.]+) MiB, peak memory ([0-9.]+) MiB$)"))) << timings;
  EXPECT_GE(std::stod(m[1]), mib * 0.99);
  EXPECT_GE(std::stod(m[2]), mib);
  const ExrImage img = readExr(out);
  ASSERT_EQ(img.width, 1920u);
  ASSERT_EQ(img.height, 1080u);
  EXPECT_GT(img.layers.at("")[(size_t(540) * 1920 + 960) * 4 + 3], 0.5f) << "grid not covering the centre";
  EXPECT_LT(wall, 60.0);
}

}  // namespace
}  // namespace shadelab
