// Procedural meshes for the built-in scenes and the tests.
#pragma once

#include "scene/scene.h"

namespace shadelab {

// A UV sphere with `rings` latitude bands and 2*rings longitude segments (rings >= 2); exact
// normals and tangents along +phi. Poles are single-row fans, so no triangle is degenerate.
Mesh makeSphere(float radius, uint32_t rings, uint32_t material = 0);

// A w x h rectangle in the z = 0 plane facing +z, split into `divisions` x `divisions` quads.
Mesh makePlane(float width, float height, uint32_t divisions = 1, uint32_t material = 0);

}  // namespace shadelab
