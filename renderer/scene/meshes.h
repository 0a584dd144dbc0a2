// Procedural meshes for the built-in scenes and the tests.
#pragma once

#include "scene/scene.h"

namespace shadelab {

// A UV sphere with `rings` latitude bands and 2*rings longitude segments (rings >= 2); exact
// normals and tangents along +phi. Poles are single-row fans, so no triangle is degenerate.
Mesh makeSphere(float radius, uint32_t rings, uint32_t material = 0);

// What makeSphere(radius, rings) holds, without building it: (rings + 1) x (2 rings + 1) vertices
// (the seam twice), 2 rings x (2 rings - 2) triangles (one per quad in the pole rows).
struct MeshSize {
  uint64_t vertices = 0, indices = 0;
  // A built-in mesh has positions, normals, tangents and uvs.
  uint64_t vertexBytes() const { return vertices * (2 * sizeof(glm::vec3) + sizeof(glm::vec4) + sizeof(glm::vec2)); }
  uint64_t indexBytes() const { return indices * sizeof(uint32_t); }
};
MeshSize sphereSize(uint32_t rings);

// A w x h rectangle in the z = 0 plane facing +z, split into `divisions` x `divisions` quads.
Mesh makePlane(float width, float height, uint32_t divisions = 1, uint32_t material = 0);

}  // namespace shadelab
