// A measured BRDF in the MERL layout, looked up on the device (docs/brdf-files.md, "Measured BRDFs
// (MERL)"). The table (renderer/brdf/merl.h) is at SL_BINDING_MEASURED: f_r already scaled by
// MERL's per-channel factors, as floats, r g b interleaved per sample, sample
// (theta_h index i, theta_d index j, phi_d index k) at 3 ((i 90 + j) 180 + k).
//
// The angles are Rusinkiewicz's half/difference angles of L and V, as MERL's
// std_coords_to_half_diff_coords computes them (L is its "in"): H = normalize(L + V),
// theta_h = angle(N, H), theta_d = angle(L, H), phi_d = the azimuth of L about H in the frame
// u = cos(theta_h) T - sin(theta_h) N, v = N x T, where T is H's direction in the tangent plane
// (BRDF Explorer's measured.func builds the same u, v by Gram-Schmidt). Only at theta_h = 0, where
// T is undefined, does the tangent X choose it (any perpendicular of N where X is zero); the model
// is isotropic, so the lookup needs no tangent frame otherwise.
//
// Interpolation: trilinear in index space, sample i at index position i (theta_h position
// sqrt(theta_h / (pi/2)) 90, theta_d position theta_d / (pi/2) 90, phi_d position phi_d / pi 180),
// so a lookup at a sample's angles returns that sample, as BRDF Explorer's floor lookup does there.
// theta_h and theta_d are clamped to the table's ends (positions 0 and 89); phi_d wraps with period
// pi (MERL's reciprocity: phi_d < 0 is phi_d + pi).
#ifndef SL_MERL_GLSL
#define SL_MERL_GLSL

#include "common/math.glsl"

layout(std430, set = 0, binding = SL_BINDING_MEASURED) readonly buffer SlMeasuredBlock { float slMeasured[]; };

vec3 slMerlSample(uint h, uint d, uint p)
{
  uint i = 3u * ((h * 90u + d) * 180u + p);
  return vec3(slMeasured[i], slMeasured[i + 1u], slMeasured[i + 2u]);
}

// An index position clamped to [0, last] (NaN to 0): its lower sample and the upper one's weight.
void slMerlAxis(float p, float last, out uint lower, out float weight)
{
  p = p > 0.0 ? min(p, last) : 0.0;
  float lo = min(floor(p), last - 1.0);
  lower = uint(lo);
  weight = p - lo;
}

// f_r of the table for light from L and view towards V at a point with normal N; 0 where either is
// at or below the horizon. Finite for every input: every index is clamped and the table is checked
// on load.
vec3 slMerlBrdf(vec3 L, vec3 V, vec3 N, vec3 X)
{
  if (!(dot(N, L) > 0.0) || !(dot(N, V) > 0.0))
    return vec3(0.0);  // NaN inputs too
  L = slNormalizeOr(L, N);
  V = slNormalizeOr(V, N);
  // N.(L + V) > 0, so L + V vanishes only by underflow at the most grazing angles.
  vec3 H = slNormalizeOr(L + V, N);
  float cosH = dot(N, H);
  vec3 tangentH = H - N * cosH;
  float sinH = length(tangentH);
  // atan2 rather than acos: acos(cos theta) loses theta near 0, where the theta_h samples crowd.
  float thetaH = slPreciseAtan(sinH, cosH);
  float thetaD = slPreciseAtan(length(cross(L, H)), dot(L, H));
  vec3 T = slNormalizeOr(tangentH, slTangentAlong(N, X));
  vec3 u = T * cosH - N * sinH, v = cross(N, T);
  float phiD = slPreciseAtan(dot(L, v), dot(L, u));
  if (phiD < 0.0)
    phiD += SL_PI;

  uint h0, d0, p0;
  float fh, fd, fp;
  slMerlAxis(sqrt(thetaH * (2.0 / SL_PI)) * 90.0, 89.0, h0, fh);
  slMerlAxis(thetaD * (2.0 / SL_PI) * 90.0, 89.0, d0, fd);
  // phi_d in [0, pi]: position 180 is sample 0 again.
  slMerlAxis(phiD * (180.0 / SL_PI), 180.0, p0, fp);
  uint p1 = (p0 + 1u) % 180u, h1 = h0 + 1u, d1 = d0 + 1u;
  vec3 a = mix(mix(slMerlSample(h0, d0, p0), slMerlSample(h0, d0, p1), fp),
               mix(slMerlSample(h0, d1, p0), slMerlSample(h0, d1, p1), fp), fd);
  vec3 b = mix(mix(slMerlSample(h1, d0, p0), slMerlSample(h1, d0, p1), fp),
               mix(slMerlSample(h1, d1, p0), slMerlSample(h1, d1, p1), fp), fd);
  return mix(a, b, fh);
}

#endif
