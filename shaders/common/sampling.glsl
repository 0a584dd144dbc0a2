// Importance sampling of directions for the BRDF lobes of the built-in models, each with its
// density (docs/lighting.md, "Sampling routines"). Everything is in the shading frame, z the
// normal, V the view direction with V.z > 0; u is a point of the unit square. A routine that reflects
// V about a sampled half vector returns L anywhere on the sphere: a direction below the horizon is a
// sample that contributes nothing, and the densities are densities of L over the whole sphere. The
// powers, logarithms and arctangents are math.glsl's precise ones (lavapipe's are off by up to
// 7,000 ulp).
#ifndef SL_SAMPLING_GLSL
#define SL_SAMPLING_GLSL

#include "common/math.glsl"

// An orthonormal frame around unit vector n (Duff et al. 2017, "Building an Orthonormal Basis,
// Revisited"): no branch but the sign, no loss of precision near either pole.
void slFrameAround(vec3 n, out vec3 t, out vec3 b)
{
  float s = n.z >= 0.0 ? 1.0 : -1.0;
  float a = -1.0 / (s + n.z);
  float c = n.x * n.y * a;
  t = vec3(1.0 + s * n.x * n.x * a, s * c, -s * n.x);
  b = vec3(c, s + n.y * n.y * a, -n.y);
}

// The direction at polar cosine cosTheta and azimuth phi about axis n.
vec3 slAround(vec3 n, float cosTheta, float phi)
{
  vec3 t, b;
  slFrameAround(n, t, b);
  float sinTheta = sqrt(max(1.0 - cosTheta * cosTheta, 0.0));
  return normalize(sinTheta * cos(phi) * t + sinTheta * sin(phi) * b + cosTheta * n);
}

// L = V reflected about the unit half vector H, and the Jacobian of H to L: p(L) = p(H) / (4 V.H).
vec3 slReflectAbout(vec3 V, vec3 H) { return 2.0 * dot(V, H) * H - V; }
float slHalfToLight(float pdfH, vec3 V, vec3 H)
{
  float VdotH = dot(V, H);
  return VdotH > 0.0 ? pdfH / (4.0 * VdotH) : 0.0;
}

// Cosine-weighted hemisphere (Malley's method: a uniform disk lifted): p(L) = L.z / pi.
vec3 slSampleCosine(vec2 u)
{
  float r = sqrt(u.x), phi = 2.0 * SL_PI * u.y;
  return vec3(r * cos(phi), r * sin(phi), sqrt(max(1.0 - u.x, 0.0)));
}
float slPdfCosine(vec3 L) { return max(L.z, 0.0) * SL_INV_PI; }

// Phong's lobe cos^n of the angle between L and the mirror direction R = (-V.x, -V.y, V.z):
// p(L) = (n + 1) / (2 pi) cos^n, over the sphere about R (Lafortune and Willems 1994).
vec3 slSamplePhongLobe(vec3 V, float n, vec2 u)
{
  vec3 R = vec3(-V.xy, V.z);
  return slAround(R, slPrecisePow(u.x, 1.0 / (n + 1.0)), 2.0 * SL_PI * u.y);
}
float slPdfPhongLobe(vec3 V, vec3 L, float n)
{
  float c = dot(vec3(-V.xy, V.z), L);
  return c > 0.0 ? (n + 1.0) / (2.0 * SL_PI) * slPrecisePow(c, n) : 0.0;
}

// Blinn's lobe: the half vector with density (n + 1) / (2 pi) (N.H)^n over the hemisphere, and L
// its reflection of V.
vec3 slSampleBlinnLobe(vec3 V, float n, vec2 u)
{
  return slReflectAbout(V, slAround(vec3(0.0, 0.0, 1.0), slPrecisePow(u.x, 1.0 / (n + 1.0)), 2.0 * SL_PI * u.y));
}
float slPdfBlinnHalf(vec3 H, float n) { return H.z > 0.0 ? (n + 1.0) / (2.0 * SL_PI) * slPrecisePow(H.z, n) : 0.0; }
float slPdfBlinnLobe(vec3 V, vec3 L, float n)
{
  vec3 H = slNormalizeOr(V + L, vec3(0.0, 0.0, 1.0));
  return slHalfToLight(slPdfBlinnHalf(H, n), V, H);
}

// The anisotropic Beckmann distribution of slopes of RMS ax, ay (Ward 1992's lobe; ax = ay = m is
// Beckmann's): the half vector with density D(H) (N.H) = exp(-tan^2 (cos^2 phi / ax^2 + sin^2 phi
// / ay^2)) / (pi ax ay (N.H)^3), sampled as Walter (2005, "Notes on the Ward BRDF") does.
vec3 slSampleBeckmannHalf(float ax, float ay, vec2 u)
{
  // phi with tan(phi) = (ay / ax) tan(2 pi u.y), on the quadrant of 2 pi u.y.
  float a = 2.0 * SL_PI * u.y;
  float phi = slPreciseAtan(ay * sin(a), ax * cos(a));
  float c = cos(phi), s = sin(phi);
  float tan2 = -slPreciseLog(max(1.0 - u.x, SL_FLT_MIN)) / (c * c / (ax * ax) + s * s / (ay * ay));
  float cosTheta = inversesqrt(1.0 + tan2);
  float sinTheta = sqrt(max(1.0 - cosTheta * cosTheta, 0.0));
  return vec3(sinTheta * c, sinTheta * s, cosTheta);
}
float slPdfBeckmannHalf(vec3 H, float ax, float ay)
{
  if (H.z <= 0.0)
    return 0.0;
  float c2 = H.z * H.z;
  // Where the denominator underflows the exponential is long 0 (as microfacet.glsl's Beckmann).
  float den = SL_PI * ax * ay * c2 * H.z;
  return den > 0.0 ? exp(-(H.x * H.x / (ax * ax) + H.y * H.y / (ay * ay)) / c2) / den : 0.0;
}
vec3 slSampleBeckmann(vec3 V, float ax, float ay, vec2 u) { return slReflectAbout(V, slSampleBeckmannHalf(ax, ay, u)); }
float slPdfBeckmann(vec3 V, vec3 L, float ax, float ay)
{
  vec3 H = slNormalizeOr(V + L, vec3(0.0, 0.0, 1.0));
  return slHalfToLight(slPdfBeckmannHalf(H, ax, ay), V, H);
}

// GGX (anisotropic roughness ax, ay): the normals visible from V (Heitz 2018, "Sampling the GGX
// Distribution of Visible Normals"), density G1(V) max(V.H, 0) D(H) / V.z, and L their reflection
// of V: p(L) = G1(V) D(H) / (4 V.z).
float slGgxD(vec3 H, float ax, float ay)
{
  if (H.z <= 0.0)
    return 0.0;
  float t = H.x * H.x / (ax * ax) + H.y * H.y / (ay * ay) + H.z * H.z;
  return 1.0 / (SL_PI * ax * ay * t * t);
}
float slGgxG1(vec3 V, float ax, float ay)
{
  float a2tan2 = (ax * ax * V.x * V.x + ay * ay * V.y * V.y) / (V.z * V.z);
  return 2.0 / (1.0 + sqrt(1.0 + a2tan2));
}
vec3 slSampleGgxVisible(vec3 V, float ax, float ay, vec2 u)
{
  // The view in the hemisphere's configuration (roughness stretched to 1), an orthonormal basis
  // about it, a point on the projected half disk, back to the ellipsoid.
  vec3 Vh = normalize(vec3(ax * V.x, ay * V.y, V.z));
  float len2 = Vh.x * Vh.x + Vh.y * Vh.y;
  vec3 T1 = len2 > 0.0 ? vec3(-Vh.y, Vh.x, 0.0) * inversesqrt(len2) : vec3(1.0, 0.0, 0.0);
  vec3 T2 = cross(Vh, T1);
  float r = sqrt(u.x), phi = 2.0 * SL_PI * u.y;
  float t1 = r * cos(phi), t2 = r * sin(phi);
  float s = 0.5 * (1.0 + Vh.z);
  t2 = (1.0 - s) * sqrt(max(1.0 - t1 * t1, 0.0)) + s * t2;
  vec3 Nh = t1 * T1 + t2 * T2 + sqrt(max(1.0 - t1 * t1 - t2 * t2, 0.0)) * Vh;
  vec3 H = normalize(vec3(ax * Nh.x, ay * Nh.y, max(Nh.z, 0.0)));
  return slReflectAbout(V, H);
}
float slPdfGgxVisible(vec3 V, vec3 L, float ax, float ay)
{
  vec3 H = slNormalizeOr(V + L, vec3(0.0, 0.0, 1.0));
  return dot(V, H) > 0.0 ? slGgxG1(V, ax, ay) * slGgxD(H, ax, ay) / (4.0 * V.z) : 0.0;
}

// Multiple importance sampling (Veach 1997): the weight of a sample from a strategy of density
// pdf taken nf times, against another of density otherPdf taken ng times. The balance heuristic,
// and the power heuristic with exponent 2.
float slMisBalance(float nf, float pdf, float ng, float otherPdf)
{
  float f = nf * pdf, g = ng * otherPdf;
  return f + g > 0.0 ? f / (f + g) : 0.0;
}
float slMisPower(float nf, float pdf, float ng, float otherPdf)
{
  float f = nf * pdf, g = ng * otherPdf;
  return f * f + g * g > 0.0 ? f * f / (f * f + g * g) : 0.0;
}

#endif
