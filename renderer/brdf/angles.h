// Directions from polar angles, as every command that takes angles reads them: theta from the
// normal (z), phi from the tangent (x) towards the bitangent (y), in degrees.
#pragma once

#include <cmath>

#include <glm/glm.hpp>

namespace shadelab {

// Computed in double and rounded once, so two commands given the same angles evaluate the model
// at the same float direction (brdf plot's --csv against brdf eval).
inline glm::vec3 directionFromDegrees(double thetaDeg, double phiDeg)
{
  const double t = glm::radians(thetaDeg), p = glm::radians(phiDeg);
  return glm::vec3(float(std::sin(t) * std::cos(p)), float(std::sin(t) * std::sin(p)), float(std::cos(t)));
}

}  // namespace shadelab
