// Readback: where the device imports host memory (VK_EXT_external_memory_host) it copies the
// image straight into RenderedImage's vectors; elsewhere through a readback buffer. Both give the
// same pixels, in half and in float.
#include <cstdint>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "render/raster.h"
#include "scene/builtin.h"
#include "testing/gpu_fixture.h"

using namespace shadelab;

namespace {

RenderedImage renderDefault(const Context& ctx, vk::Format format, uint32_t w, uint32_t h)
{
  const Scene scene = makeDefaultScene();
  const BrdfModel model = resolveModel("blinn-phong");
  RasterRenderer r(ctx);
  r.setScene(scene, model, instanceParams(scene, model));
  return r.render(scene.cameras[0], RenderOptions{.width = w, .height = h, .colorFormat = format});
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
  // Rows of 96 and of 33 pixels (264 bytes in half: where the device pads a linear image's rows,
  // render() copies instead of drawing into the vector).
  for (vk::Format format : {vk::Format::eR16G16B16A16Sfloat, vk::Format::eR32G32B32A32Sfloat})
    for (auto [w, h] : {std::pair(96u, 54u), std::pair(33u, 17u)}) {
      SCOPED_TRACE(vk::to_string(format) + " " + std::to_string(w) + "x" + std::to_string(h));
      const RenderedImage a = renderDefault(imported, format, w, h), b = renderDefault(buffered, format, w, h);
      EXPECT_EQ(a.rgbaHalf, b.rgbaHalf);
      EXPECT_EQ(a.rgba, b.rgba);
      EXPECT_EQ(a.rgbaHalf.size() + a.rgba.size(), size_t(w) * h * 4);
    }
  EXPECT_EQ(buffered.validationLog().count, 0u);
}

}  // namespace
