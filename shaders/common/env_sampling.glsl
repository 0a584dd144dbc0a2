// Sampling the environment's piecewise-constant 2D distribution (as pbrt-v4's
// PiecewiseConstant2D): a row from the marginal CDF, then a texel from that row's CDF, each
// continuous within its cell, so the density is constant over a texel. The including shader
// declares slEnvConditional[] and slEnvMarginal[] (env_layout.h's buffers) and defines
// SL_ENV_WIDTH and SL_ENV_HEIGHT, or passes them (docs/lighting.md).
#ifndef SL_ENV_SAMPLING_GLSL
#define SL_ENV_SAMPLING_GLSL

#include "common/math.glsl"

// The largest i in [0, n) with cdf[first + i] <= u (binary search; cdf[first] = 0, cdf[first + n] = 1).
#define SL_ENV_FIND(buffer, first, n, u, out_i)         \
  {                                                    \
    uint lo_ = 0u, hi_ = (n);                          \
    while (hi_ - lo_ > 1u) {                           \
      uint mid_ = (lo_ + hi_) / 2u;                    \
      bool below_ = buffer[(first) + mid_] <= (u);     \
      lo_ = below_ ? mid_ : lo_;                       \
      hi_ = below_ ? hi_ : mid_;                       \
    }                                                  \
    out_i = lo_;                                       \
  }

// The point of the unit square (x to the right, y down the rows) for u, and its density there.
vec2 slSampleEnvironment(vec2 u, uint width, uint height, out float pdf)
{
  uint row;
  SL_ENV_FIND(slEnvMarginal, 0u, height, u.y, row);
  float r0 = slEnvMarginal[row], r1 = slEnvMarginal[row + 1u];
  // Within the cell: below 1, so the point stays in it.
  float y = (float(row) + clamp((u.y - r0) / max(r1 - r0, SL_FLT_MIN), 0.0, 0.99999994)) / float(height);
  uint first = row * (width + 1u), column;
  SL_ENV_FIND(slEnvConditional, first, width, u.x, column);
  float c0 = slEnvConditional[first + column], c1 = slEnvConditional[first + column + 1u];
  float x = (float(column) + clamp((u.x - c0) / max(c1 - c0, SL_FLT_MIN), 0.0, 0.99999994)) / float(width);
  // The density over the unit square: the cell's two probabilities over its area.
  pdf = (r1 - r0) * (c1 - c0) * float(width) * float(height);
  return vec2(x, y);
}

// The density over the unit square at point p (as slSampleEnvironment's).
float slEnvironmentPdf(vec2 p, uint width, uint height)
{
  uint column = min(uint(p.x * float(width)), width - 1u), row = min(uint(p.y * float(height)), height - 1u);
  uint first = row * (width + 1u);
  return (slEnvMarginal[row + 1u] - slEnvMarginal[row]) * (slEnvConditional[first + column + 1u] - slEnvConditional[first + column]) *
         float(width) * float(height);
}

// Density over the unit square to density over solid angle, at polar angle theta = pi y of an
// equirectangular map: d(omega) = 2 pi^2 sin(theta) dx dy.
float slEnvSolidAnglePdf(float pdf, float y)
{
  float s = sin(SL_PI * min(y, 1.0 - y));  // the nearer pole's side: no cancellation in pi - pi y
  return s > 0.0 ? pdf / (2.0 * SL_PI * SL_PI * s) : 0.0;
}

#endif
