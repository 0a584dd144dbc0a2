#include "brdf/merl.h"

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <string>

#include "error.h"

namespace shadelab {

// The files are written on little-endian machines (x86), and read here with memcpy.
static_assert(std::endian::native == std::endian::little, "MERL files are little-endian");

namespace {

constexpr double kHalfPi = 1.57079632679489661923;

std::string degrees(double radians)
{
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", radians * 57.295779513082320877);
  return buf;
}

std::string number(double v)
{
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

}  // namespace

glm::dvec3 merlSampleAngles(uint32_t thetaH, uint32_t thetaD, uint32_t phiD)
{
  const double h = double(thetaH) / MerlTable::kThetaH;
  return {h * h * kHalfPi, double(thetaD) / MerlTable::kThetaD * kHalfPi, double(phiD) / MerlTable::kPhiD * 2.0 * kHalfPi};
}

MerlTable readMerl(const std::filesystem::path& path)
{
  const std::string file = path.string();
  std::error_code ec;
  std::ifstream in(path, std::ios::binary);
  if (!in || std::filesystem::is_directory(path, ec)) throw Error(file + ": cannot read the MERL file");
  const uint64_t bytes = std::filesystem::file_size(path, ec);
  if (ec) throw Error(file + ": cannot read the MERL file (" + ec.message() + ")");
  const std::string expected = "a MERL file of 90 x 90 x 180 samples is " + std::to_string(MerlTable::kFileBytes) +
                               " bytes (three int32 dimensions, then 3 x " + std::to_string(MerlTable::kSamples) + " doubles)";
  int32_t dims[3] = {};
  if (bytes < sizeof(dims) || !in.read(reinterpret_cast<char*>(dims), sizeof(dims)))
    throw Error(file + ": truncated: " + std::to_string(bytes) + " bytes, no header; " + expected);
  if (dims[0] != int32_t(MerlTable::kThetaH) || dims[1] != int32_t(MerlTable::kThetaD) || dims[2] != int32_t(MerlTable::kPhiD))
    throw Error(file + ": dimensions " + std::to_string(dims[0]) + " x " + std::to_string(dims[1]) + " x " +
                std::to_string(dims[2]) + "; a MERL file has 90 x 90 x 180 (theta_h, theta_d, phi_d)");
  if (bytes < MerlTable::kFileBytes)
    throw Error(file + ": truncated: " + std::to_string(bytes) + " bytes, " + std::to_string(MerlTable::kFileBytes - bytes) +
                " short; " + expected);
  if (bytes > MerlTable::kFileBytes)
    throw Error(file + ": " + std::to_string(bytes - MerlTable::kFileBytes) + " trailing bytes after the table; " + expected);

  // Read as doubles in one piece, then checked and converted channel by channel.
  std::unique_ptr<double[]> raw(new double[3 * MerlTable::kSamples]);
  if (!in.read(reinterpret_cast<char*>(raw.get()), std::streamsize(3 * MerlTable::kSamples * sizeof(double))))
    throw Error(file + ": cannot read the MERL file's table");
  MerlTable table;
  table.rgb.resize(3 * MerlTable::kSamples);
  static constexpr const char* kChannel[3] = {"red", "green", "blue"};
  for (size_t c = 0; c < 3; ++c) {
    const double* channel = raw.get() + c * MerlTable::kSamples;
    for (size_t i = 0; i < MerlTable::kSamples; ++i) {
      const double v = channel[i], scaled = v * MerlTable::kScale[c];
      // One comparison in the common case; the message says which of the bad kinds it is.
      if (!(v >= 0.0 && scaled <= double(std::numeric_limits<float>::max()))) {
        const uint32_t h = uint32_t(i / (MerlTable::kThetaD * MerlTable::kPhiD));
        const uint32_t d = uint32_t(i / MerlTable::kPhiD % MerlTable::kThetaD), p = uint32_t(i % MerlTable::kPhiD);
        const glm::dvec3 a = merlSampleAngles(h, d, p);
        const std::string what = std::isnan(v)   ? "is NaN"
                                 : std::isinf(v) ? "is infinite"
                                 : v < 0.0       ? "is negative (" + number(v) + ")"
                                                 : "is beyond a float's range once scaled (" + number(v) + ")";
        throw Error(file + ": the " + kChannel[c] + " entry " + std::to_string(i) + " (theta_h index " + std::to_string(h) +
                    ", theta_d index " + std::to_string(d) + ", phi_d index " + std::to_string(p) + "; theta_h " + degrees(a.x) +
                    " deg, theta_d " + degrees(a.y) + " deg, phi_d " + degrees(a.z) + " deg) " + what +
                    "; a MERL table holds f_r >= 0");
      }
      table.rgb[3 * i + c] = float(scaled);
    }
  }
  return table;
}

BrdfModel loadMerlFile(const std::filesystem::path& path)
{
  BrdfModel model;
  model.name = path.stem().string();
  model.file = path.string();
  model.summary = "measured BRDF (MERL, 90 x 90 x 180 half-angle table)";
  model.measured = std::make_shared<const MerlTable>(readMerl(path));
  // The lookup needs only N, L and V (isotropic; shaders/brdf/merl.glsl).
  model.readsTangentFrame = false;
  return model;
}

}  // namespace shadelab
