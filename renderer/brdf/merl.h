// Measured BRDFs in the MERL binary format (Matusik et al. 2003; read as MERL's BRDFRead.cpp and
// BRDF Explorer's BRDFMeasuredMERL read it): three int32 dimensions (90, 90, 180), then
// 3 x 90 x 90 x 180 doubles, planar (all red, then all green, then all blue), indexed by
// theta_h_index * (90 * 180) + theta_d_index * 180 + phi_d_index and scaled per channel by
// 1/1500, 1.15/1500, 1.66/1500. The device evaluates it (shaders/brdf/merl.glsl); docs/brdf-files.md,
// "Measured BRDFs (MERL)".
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

#include <glm/glm.hpp>

#include "brdf/model.h"

namespace shadelab {

struct MerlTable {
  static constexpr uint32_t kThetaH = 90, kThetaD = 90, kPhiD = 180;
  static constexpr size_t kSamples = size_t(kThetaH) * kThetaD * kPhiD;
  // The file's size: the three dimensions, then three channels of doubles.
  static constexpr uint64_t kFileBytes = 3 * sizeof(int32_t) + 3 * kSamples * sizeof(double);
  // The per-channel scale factors of MERL's BRDFRead.cpp (RED_SCALE, GREEN_SCALE, BLUE_SCALE).
  static constexpr double kScale[3] = {1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0};

  // f_r per sample, scaled, as floats and interleaved (r, g, b of sample 0, then sample 1, ...): the
  // device's layout, so a lookup's three channels are adjacent (17.5 MB).
  std::vector<float> rgb;

  static constexpr size_t index(uint32_t thetaH, uint32_t thetaD, uint32_t phiD)
  {
    return (size_t(thetaH) * kThetaD + thetaD) * kPhiD + phiD;
  }
  glm::vec3 at(size_t sample) const { return {rgb[3 * sample], rgb[3 * sample + 1], rgb[3 * sample + 2]}; }
};

// The angles (radians) of sample (i, j, k): theta_h = (i / 90)^2 pi/2 (the table is denser near
// the specular peak), theta_d = j / 90 pi/2, phi_d = k / 180 pi.
glm::dvec3 merlSampleAngles(uint32_t thetaH, uint32_t thetaD, uint32_t phiD);

// Reads a MERL .binary file. Throws Error "FILE: what is wrong" when it cannot be read, is shorter
// or longer than 90 x 90 x 180 samples take, has other dimensions, or holds an entry that is
// negative, NaN, infinite or beyond a float once scaled (naming the first one's channel, index and
// angles).
MerlTable readMerl(const std::filesystem::path& path);

// The model of a MERL file: named after the file's stem, no parameters, the table shared by copies.
BrdfModel loadMerlFile(const std::filesystem::path& path);

}  // namespace shadelab
