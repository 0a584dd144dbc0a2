// A mesh's streams (scene/stream.h) on the device: where the device imports host memory the
// buffers are the streams' own pages, which outlive the mesh while a buffer holds them; a stream a
// mesh lacks reads its default at stride 0. Every path gives the same pixels as the others.
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "error.h"
#include "render/aov.h"
#include "render/raster.h"
#include "scene/builtin.h"
#include "scene/meshes.h"
#include "testing/gpu_fixture.h"

using namespace shadelab;

namespace {

class Streams : public shadelab::testing::GpuTest {};

constexpr Shading kShadings[] = {Shading::Flat, Shading::Gouraud, Shading::Phong};

RenderedImage renderScene(const Context& ctx, const Scene& scene, Shading shading, const char* brdf = "ward")
{
  const BrdfModel model = resolveModel(brdf);
  RasterRenderer r(ctx);
  r.setScene(scene, model, instanceParams(scene, model));
  return r.render(scene.cameras[0], RenderOptions{.width = 96, .height = 54, .shading = shading});
}

bool importsInPlace(const Context& ctx)
{
  const auto type = ctx.deviceInfo().type;
  return ctx.hostImportAlignment() != 0 && kStreamPage % ctx.hostImportAlignment() == 0 &&
         (type == vk::PhysicalDeviceType::eCpu || type == vk::PhysicalDeviceType::eIntegratedGpu);
}

TEST(StreamPages, AreWholePagesAndLiveWhileRetained)
{
  Stream<glm::vec3> s(1000);
  for (size_t i = 0; i < s.size(); ++i)
    s[i] = glm::vec3(float(i));
  ASSERT_EQ(reinterpret_cast<uintptr_t>(s.data()) % kStreamPage, 0u);
  const glm::vec3* pages = s.data();
  EXPECT_EQ(stream_pages::retain(pages), 3 * kStreamPage);  // 12000 bytes
  s = Stream<glm::vec3>();                                  // the vector lets go; the pages stay
  EXPECT_EQ(pages[999], glm::vec3(999.0f));
  stream_pages::release(pages);
}

TEST_F(Streams, TheDeviceDrawsFromTheStreamsThemselves)
{
  if (!importsInPlace(ctx())) GTEST_SKIP() << ctx().deviceInfo().name << " copies the streams (a GPU, or no import)";
  const Scene scene = makeDefaultScene();
  const BrdfModel model = resolveModel("lambert");
  RasterRenderer r(ctx());
  r.setScene(scene, model, instanceParams(scene, model));
  const GpuScene& g = r.gpuScene();
  ASSERT_EQ(g.meshes.size(), scene.meshes.size());
  for (size_t m = 0; m < scene.meshes.size(); ++m) {
    EXPECT_EQ(g.meshes[m].positions.mapped, scene.meshes[m].positions.data()) << m;
    EXPECT_EQ(g.meshes[m].normals.mapped, scene.meshes[m].normals.data()) << m;
    EXPECT_EQ(g.meshes[m].tangents.mapped, scene.meshes[m].tangents.data()) << m;
    EXPECT_EQ(g.meshes[m].uvs.mapped, scene.meshes[m].uvs.data()) << m;
    EXPECT_EQ(g.meshes[m].indices.mapped, scene.meshes[m].indices.data()) << m;
    EXPECT_FALSE(*g.meshes[m].colors.buffer) << "the built-in meshes have no colour stream";
  }
}

TEST_F(Streams, ImportedAndCopiedStreamsDrawTheSamePixels)
{
  Context copied(ContextOptions{.validation = true, .device = ctx().deviceInfo().name, .hostImport = false});
  const Scene scene = makeDefaultScene({.tessellation = 8});
  for (Shading shading : kShadings) {
    SCOPED_TRACE(static_cast<int>(shading));
    const RenderedImage a = renderScene(ctx(), scene, shading), b = renderScene(copied, scene, shading);
    ASSERT_EQ(a.rgba.size(), size_t(96) * 54 * 4);
    EXPECT_EQ(a.rgba, b.rgba);
  }
  EXPECT_EQ(copied.validationLog().count, 0u);
}

TEST_F(Streams, TheSceneMayGoBeforeItsDeviceCopy)
{
  const Scene kept = makeDefaultScene({.tessellation = 8});
  const BrdfModel model = resolveModel("blinn-phong");
  const RenderOptions options{.width = 96, .height = 54};
  RasterRenderer r(ctx());
  {
    const Scene gone = makeDefaultScene({.tessellation = 8});
    r.setScene(gone, model, instanceParams(gone, model));
  }
  const RenderedImage after = r.render(kept.cameras[0], options);
  ASSERT_EQ(after.rgba.size(), size_t(96) * 54 * 4);
  r.setScene(kept, model, instanceParams(kept, model));
  EXPECT_EQ(after.rgba, r.render(kept.cameras[0], options).rgba);
}

// Where a mesh has no tangent, uv or colour stream, every vertex reads kDefaultTangent, kDefaultUv
// and kDefaultColor: the same pixels as streams that hold those values, at every shading, with an
// anisotropic model (which reads the tangent).
TEST_F(Streams, AMissingStreamIsItsDefaultAtEveryVertex)
{
  Scene lean = makeDefaultScene({.tessellation = 8});
  for (Mesh& m : lean.meshes) {
    m.tangents = {};
    m.uvs = {};
    m.colors = {};
  }
  Scene full = lean;
  for (Mesh& m : full.meshes) {
    m.tangents.assign(m.vertexCount(), kDefaultTangent);
    m.uvs.assign(m.vertexCount(), kDefaultUv);
    m.colors.assign(m.vertexCount(), kDefaultColor);
  }
  for (Shading shading : kShadings) {
    SCOPED_TRACE(static_cast<int>(shading));
    const RenderedImage a = renderScene(ctx(), lean, shading), b = renderScene(ctx(), full, shading);
    EXPECT_EQ(a.rgba, b.rgba);
    // Not a blank image: the spheres and the floor cover a good part of it.
    ASSERT_EQ(a.rgba.size(), size_t(96) * 54 * 4);
    size_t lit = 0;
    for (size_t i = 0; i < a.rgba.size(); i += 4)
      lit += a.rgba[i] > 0.0f;
    EXPECT_GT(lit, a.rgba.size() / 16);
  }
}

// On a CPU device a pass ends its rendering and begins it again every so many triangles, so that
// the binning memory stays small: the same pixels as one rendering, at every shading, through
// several accumulated passes, with 4x multisampling and for the AOV layers.
TEST_F(Streams, APassInSeveralRenderingsDrawsWhatOneDraws)
{
  const Scene scene = makeDefaultScene({.tessellation = 16});
  const BrdfModel model = resolveModel("ggx");
  RasterRenderer r(ctx());
  r.setScene(scene, model, instanceParams(scene, model));
  ASSERT_GT(r.gpuScene().triangleCount, 20000u);
  struct Case {
    const char* name;
    RenderOptions options;
  };
  const Case cases[] = {{"flat", {.width = 96, .height = 54, .shading = Shading::Flat}},
                        {"gouraud", {.width = 96, .height = 54, .shading = Shading::Gouraud}},
                        {"phong, 4 passes", {.width = 96, .height = 54, .samplesPerPixel = 4, .filter = PixelFilter::Gaussian}},
                        {"4x msaa", {.width = 96, .height = 54, .samplesPerPixel = 4, .filter = PixelFilter::Box}},
                        {"aovs", {.width = 96, .height = 54, .aovs = 0xFFu}}};  // every layer
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    r.setTrianglesPerRendering(UINT64_MAX);
    const RenderedImage one = r.render(scene.cameras[0], c.options);
    r.setTrianglesPerRendering(1000);  // a resumed rendering about every draw
    const RenderedImage several = r.render(scene.cameras[0], c.options);
    ASSERT_EQ(one.rgba.size(), size_t(96) * 54 * 4);
    EXPECT_EQ(one.rgba, several.rgba);
    EXPECT_EQ(one.aovs.positionDepth, several.aovs.positionDepth);
    EXPECT_EQ(one.aovs.ids, several.aovs.ids);
  }
}

// Flat shading pulls a mesh's positions through one storage buffer: a mesh past what one reaches
// is refused by name, not drawn out of spec; the other shadings draw it.
TEST_F(Streams, FlatShadingRefusesAMeshBeyondAStorageBuffer)
{
  const uint64_t limit = ctx().limits().maxStorageBufferRange;
  if (limit > (uint64_t(1) << 28))
    GTEST_SKIP() << ctx().deviceInfo().name << "'s storage buffers reach " << (limit >> 20) << " MiB, too many for a test";
  Scene scene = makeDefaultScene({.tessellation = 4});
  Mesh big;
  big.name = "big";
  big.positions.assign(limit / sizeof(glm::vec3) + 1, glm::vec3(0.0f));  // no normals: the default is read
  big.indices = {0, 1, 2};
  scene.meshes.push_back(std::move(big));
  scene.instances.push_back(Instance{.mesh = uint32_t(scene.meshes.size() - 1), .node = "big"});
  const BrdfModel model = resolveModel("lambert");
  RasterRenderer r(ctx());
  r.setScene(scene, model, instanceParams(scene, model));
  const RenderOptions phong{.width = 32, .height = 18};
  EXPECT_EQ(r.render(scene.cameras[0], phong).rgba.size(), size_t(32) * 18 * 4);
  try {
    r.render(scene.cameras[0], RenderOptions{.width = 32, .height = 18, .shading = Shading::Flat});
    ADD_FAILURE() << "flat shading drew a mesh past maxStorageBufferRange";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("mesh 'big'"), std::string::npos) << what;
    EXPECT_NE(what.find("maxStorageBufferRange"), std::string::npos) << what;
  }
}

}  // namespace
