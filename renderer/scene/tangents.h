// Tangent generation for meshes without TANGENT: per-triangle tangents from the UV gradients,
// accumulated per vertex (area-weighted), Gram-Schmidt orthogonalised against the normal. Not
// MikkTSpace: normal maps baked with MikkTSpace can show small seams (docs/gltf.md).
#pragma once

#include "scene/scene.h"

namespace shadelab {

// Fills `mesh`.tangents, one per vertex; vertices whose UVs are degenerate get any unit
// vector perpendicular to the normal. Sets mesh.hasTangents = false.
void generateTangents(Mesh& mesh);

}  // namespace shadelab
