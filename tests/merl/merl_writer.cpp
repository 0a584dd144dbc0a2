#include "merl/merl_writer.h"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "brdf/merl.h"

namespace shadelab::testing {

std::vector<double> merlEntries(const MerlFunction& f)
{
  std::vector<double> entries(3 * MerlTable::kSamples);
  for (uint32_t h = 0; h < MerlTable::kThetaH; ++h)
    for (uint32_t d = 0; d < MerlTable::kThetaD; ++d)
      for (uint32_t p = 0; p < MerlTable::kPhiD; ++p) {
        const glm::dvec3 a = merlSampleAngles(h, d, p);
        const glm::dvec3 v = f(a.x, a.y, a.z);
        const size_t i = MerlTable::index(h, d, p);
        for (int c = 0; c < 3; ++c)
          entries[size_t(c) * MerlTable::kSamples + i] = v[c] / MerlTable::kScale[c];
      }
  return entries;
}

void writeMerlFile(const std::string& path, const std::vector<double>& entries, std::array<int32_t, 3> dims)
{
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(dims.data()), sizeof(dims));
  out.write(reinterpret_cast<const char*>(entries.data()), std::streamsize(entries.size() * sizeof(double)));
  if (!out) throw std::runtime_error("cannot write " + path);
}

std::pair<glm::dvec3, glm::dvec3> merlDirections(double thetaH, double thetaD, double phiD, double phiH)
{
  // In the difference frame H is z; L is the difference vector and V its mirror about H. Rotating
  // by theta_h about y, then by phi_h about z, undoes std_coords_to_half_diff_coords.
  const glm::dvec3 d(std::sin(thetaD) * std::cos(phiD), std::sin(thetaD) * std::sin(phiD), std::cos(thetaD));
  auto toLocal = [&](glm::dvec3 v) {
    const glm::dvec3 r(v.x * std::cos(thetaH) + v.z * std::sin(thetaH), v.y, -v.x * std::sin(thetaH) + v.z * std::cos(thetaH));
    return glm::dvec3(r.x * std::cos(phiH) - r.y * std::sin(phiH), r.x * std::sin(phiH) + r.y * std::cos(phiH), r.z);
  };
  return {toLocal(d), toLocal(glm::dvec3(-d.x, -d.y, d.z))};
}

}  // namespace shadelab::testing
