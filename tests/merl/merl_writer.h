// MERL .binary files for the tests (renderer/brdf/merl.h): an analytic f_r tabulated at the table's
// sample angles and stored as MERL's format stores it (each channel divided by its scale factor,
// planar r, g, b), and the directions of given half/difference angles.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

namespace shadelab::testing {

// f_r(theta_h, theta_d, phi_d), radians, per channel.
using MerlFunction = std::function<glm::dvec3(double thetaH, double thetaD, double phiD)>;

// The file's 3 x 90 x 90 x 180 entries for `f`: planar, divided by the scale factors.
std::vector<double> merlEntries(const MerlFunction& f);

// Writes the dimensions, then the entries as they are (any count: the bad-file tests write wrong ones).
void writeMerlFile(const std::string& path, const std::vector<double>& entries, std::array<int32_t, 3> dims = {90, 90, 180});

// L and V in the frame N = z, X = x, Y = y whose half vector makes theta_h with N at azimuth phiH and
// whose difference angles are theta_d, phi_d (MERL's std_coords_to_half_diff_coords, inverted).
std::pair<glm::dvec3, glm::dvec3> merlDirections(double thetaH, double thetaD, double phiD, double phiH = 0.0);

}  // namespace shadelab::testing
