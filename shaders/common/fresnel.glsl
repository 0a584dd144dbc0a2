// Fresnel reflectance, unpolarised, for light arriving from a medium of index 1 (air).
// cosTheta: cosine of the angle between the incident direction and the (micro)facet normal.
// Used by the built-in models (shaders/brdf/) and the ray tracer's reflection weight (ray/raytrace.comp).
#ifndef SL_FRESNEL_GLSL
#define SL_FRESNEL_GLSL

// Exact Fresnel for a dielectric of relative index eta = n_t / n_i (Cook and Torrance 1982, eq. in
// their appendix): with g = sqrt(eta^2 - 1 + c^2),
//   F = 1/2 ((g - c)/(g + c))^2 (1 + ((c (g + c) - 1)/(c (g - c) + 1))^2),
// 1 under total internal reflection (g^2 < 0). F(1) = ((eta-1)/(eta+1))^2, F(0) = 1.
float slFresnelDielectric(float cosTheta, float eta)
{
  float c = clamp(cosTheta, 0.0, 1.0);
  float g2 = eta * eta - 1.0 + c * c;
  if (g2 <= 0.0)
    return 1.0;
  float g = sqrt(g2);
  float sum = g + c;
  if (sum <= 1e-30)  // eta = 1 at grazing: the limit is 1
    return 1.0;
  float a = (g - c) / sum;
  float num = c * sum - 1.0;
  float den = max(c * (g - c) + 1.0, 1e-30);
  float b = num / den;
  return clamp(0.5 * a * a * (1.0 + b * b), 0.0, 1.0);
}

// Exact Fresnel for a conductor of complex index eta + i k, per channel: with
// t = sqrt((eta^2 - k^2 - s^2)^2 + 4 eta^2 k^2) (= a^2 + b^2), a = sqrt((t + eta^2 - k^2 - s^2)/2),
//   R_s = (t - 2 a c + c^2) / (t + 2 a c + c^2),
//   R_p = R_s (t c^2 - 2 a c s^2 + s^4) / (t c^2 + 2 a c s^2 + s^4),  F = (R_s + R_p)/2,
// s^2 = 1 - c^2. k = 0 gives the dielectric values for eta >= 1. eta is clamped to [1e-4, 1e4] and
// k to [0, 1e4].
vec3 slFresnelConductor(float cosTheta, vec3 eta, vec3 k)
{
  float c = clamp(cosTheta, 0.0, 1.0);
  float c2 = c * c;
  float s2 = max(1.0 - c2, 0.0);
  // Clamped so the squares below stay finite in single precision.
  vec3 e = clamp(eta, vec3(1e-4), vec3(1e4));
  k = clamp(k, vec3(0.0), vec3(1e4));
  vec3 d = e * e - k * k - vec3(s2);
  vec3 t = sqrt(d * d + 4.0 * e * e * k * k);
  vec3 a = sqrt(max(0.5 * (t + d), vec3(0.0)));
  vec3 rs = (t - 2.0 * a * c + c2) / max(t + 2.0 * a * c + c2, vec3(1e-30));
  vec3 pn = t * c2 - 2.0 * a * c * s2 + s2 * s2;
  vec3 pd = max(t * c2 + 2.0 * a * c * s2 + s2 * s2, vec3(1e-30));
  vec3 rp = rs * pn / pd;
  return clamp(0.5 * (rs + rp), vec3(0.0), vec3(1.0));
}

// Schlick's approximation: F0 + (1 - F0)(1 - c)^5.
vec3 slFresnelSchlick(float cosTheta, vec3 f0)
{
  float m = clamp(1.0 - cosTheta, 0.0, 1.0);
  float m2 = m * m;
  return f0 + (vec3(1.0) - f0) * (m2 * m2 * m);
}

float slFresnelSchlick(float cosTheta, float f0)
{
  float m = clamp(1.0 - cosTheta, 0.0, 1.0);
  float m2 = m * m;
  return f0 + (1.0 - f0) * (m2 * m2 * m);
}

// The relative index of a dielectric whose normal-incidence reflectance is f0:
// eta = (1 + sqrt(f0)) / (1 - sqrt(f0)), with sqrt(f0) clamped to [0, 0.9999] (eta <= 19999).
float slFresnelEtaFromF0(float f0)
{
  float s = clamp(sqrt(max(f0, 0.0)), 0.0, 0.9999);
  return (1.0 + s) / (1.0 - s);
}

#endif
