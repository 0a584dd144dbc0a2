// What the benchmark draws beyond the built-in scenes: a ring of N lights (cost against light
// count) and the null model of the floor case.
#pragma once

#include "brdf/model.h"
#include "scene/scene.h"

namespace shadelab {

// Replaces the scene's lights with `count` point lights evenly spaced on a circle around the
// scene's bounds, in front of it; their intensities sum to the default key light's, so the image
// stays about as bright whatever the count.
void ringLights(Scene& scene, uint32_t count);

// A model whose BRDF returns 0. The null case draws it with the Phong vertex stage and the
// uv-inspection fragment shader (Output::Uv): same geometry, no lighting, a trivial fragment shader.
const BrdfModel& nullModel();

}  // namespace shadelab
