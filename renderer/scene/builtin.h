// Built-in procedural scenes: no files needed.
#pragma once

#include "scene/scene.h"

namespace shadelab {

struct DefaultSceneOptions {
  uint32_t tessellation = 32;  // sphere latitude rings; coarse enough that Gouraud visibly differs
};

// The default scene (docs/architecture.md): a 5x5 grid of spheres of radius 0.4 spaced 1.0 apart in
// x and y around the origin at z = 0, a back plane at z = -1, a perspective camera at (0, 0, 6)
// looking at the origin with a 45 degree vertical field of view, one point and one directional
// light. Sphere (row, column) is instance 5 * row + column, row 0 at the top, column 0 at the left.
Scene makeDefaultScene(const DefaultSceneOptions& options = {});

}  // namespace shadelab
