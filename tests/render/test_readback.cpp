// Readback: where the device imports host memory (VK_EXT_external_memory_host) it copies the
// image straight into RenderedImage's vectors; elsewhere through a readback buffer. Both give the
// same pixels, in half and in float.
#include <cstdint>

#include <gtest/gtest.h>

#include "render/raster.h"
#include "scene/builtin.h"
#include "testing/gpu_fixture.h"

using namespace shadelab;

namespace {

RenderedImage renderDefault(const Context& ctx, vk::Format format)
{
  const Scene scene = makeDefaultScene();
  const BrdfModel model = resolveModel("blinn-phong");
  RasterRenderer r(ctx);
  r.setScene(scene, model, instanceParams(scene, model));
  return r.render(scene.cameras[0], RenderOptions{.width = 96, .height = 54, .colorFormat = format});
}

class Readback : public shadelab::testing::GpuTest {};

TEST(HostVector, IsBlockAligned)
{
  HostVector<uint16_t> v(1000);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(v.data()) % kHostBlock, 0u);
}

TEST_F(Readback, ImportedAndBufferedGiveTheSamePixels)
{
  const Context& imported = ctx();
  Context buffered(ContextOptions{.validation = true, .device = imported.deviceInfo().name, .hostImport = false});
  EXPECT_EQ(buffered.hostImportAlignment(), 0u);
  if (imported.hostImportAlignment() == 0)
    GTEST_SKIP() << imported.deviceInfo().name << " has no VK_EXT_external_memory_host; only the buffer path exists";
  for (vk::Format format : {vk::Format::eR16G16B16A16Sfloat, vk::Format::eR32G32B32A32Sfloat}) {
    const RenderedImage a = renderDefault(imported, format), b = renderDefault(buffered, format);
    EXPECT_EQ(a.rgbaHalf, b.rgbaHalf) << vk::to_string(format);
    EXPECT_EQ(a.rgba, b.rgba) << vk::to_string(format);
    EXPECT_FALSE(a.rgbaHalf.empty() && a.rgba.empty());
  }
  EXPECT_EQ(buffered.validationLog().count, 0u);
}

}  // namespace
