// Valid scenes whose image comes out empty (#22, row 19): a triangle too small for the camera, or
// cut away by the near plane, renders with a warning that says what to check, not silently black.
#include <gtest/gtest.h>

#include "testing/gltf_writer.h"
#include "testing/run.h"
#include "testing/temp_dir.h"

using shadelab::testing::GltfStorage;
using shadelab::testing::GltfWriter;
using shadelab::testing::runShadelab;

namespace {

class DegenerateScene : public shadelab::testing::TempDirTest {
protected:
  DegenerateScene() : TempDirTest("degenerate") {}
  // One triangle of side `size` at the origin, seen from z = 5 by a camera with near plane `znear`.
  std::string scene(float size, float znear)
  {
    GltfWriter w;
    const int pos = w.addPositions({{0.0f, 0.0f, 0.0f}, {size, 0.0f, 0.0f}, {0.0f, size, 0.0f}});
    const int mesh = w.addMesh({{"attributes", {{"POSITION", pos}}}});
    w.doc["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", znear}, {"zfar", 100.0}}}}};
    const int triangle = w.addNode({{"mesh", mesh}});
    const int camera = w.addNode({{"camera", 0}, {"translation", {0.0, 0.0, 5.0}}});
    w.setScene({triangle, camera});
    return w.write(dir, "scene", GltfStorage::Glb).string();
  }
};

}  // namespace

TEST_F(DegenerateScene, EmptyImagesWarn)
{
  const std::pair<float, float> cases[] = {{1e-10f, 0.1f}, {1.0f, 10.0f}};  // (size, znear)
  for (const auto& [size, znear] : cases) {
    const auto r = runShadelab("render " + scene(size, znear) + " -o " + path("x.exr") + " -W 64 -H 64 --validate");
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("warning: nothing of"), std::string::npos) << size << " " << znear << ": " << r.err;
    EXPECT_NE(r.err.find("near and far planes"), std::string::npos) << r.err;
  }
  // The same triangle at a size the camera sees renders without the warning.
  const auto r = runShadelab("render " + scene(1.0f, 0.1f) + " -o " + path("x.exr") + " -W 64 -H 64 --validate");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err.find("warning: nothing of"), std::string::npos) << r.err;
}
