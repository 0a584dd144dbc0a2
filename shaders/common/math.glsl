// Constants and small helpers shared by every shader, and shadelab's precise versions of some
// built-in functions.
//
// acos, asin, atan, log, log2 and pow to a few ulp (shadelab's precision guarantee for a model's
// code, docs/brdf-files.md, "Precision"). GLSL leaves their precision to the implementation (Vulkan
// allows acos 4096 ulp), and llvmpipe (Mesa 22.3) uses short polynomials: acos and asin are off by
// up to 1.6e-4 and 3.9e-4 rad, atan by 3.3e-6 rad and 2e-5 relative near 0, log2 by 1.5e-7
// absolute (thousands of ulp near 1), which pow multiplies by its exponent (measured). The compat
// layer (renderer/brdf/compat.cpp) compiles a model's acos/asin/atan/log/log2/pow as these (the
// generated sl_brdf_model.glsl includes this file before the model's code where it calls them,
// the raster shaders before every model's code; every name here has the sl/SL_ prefix, so user
// files keep their own PI, sqr, ...). shadelab's own code calls them by name.
//
// slPreciseAtan(y, x) = atan2(y, x): reduced to t = min/max in [0, 1] and, above tan(pi/8), to
// (min - max)/(min + max) about pi/4, then Cephes' atanf polynomial (relative error 1.9e-7 on
// |t| <= tan(pi/8)); pi/4, pi/2 and pi are added as a two-float sum so the result keeps the
// polynomial's precision near pi/2 and pi. atan(0, 0) = 0 (as C's atan2; GLSL: undefined).
// slPreciseAcos(x) = atan2(sqrt((1 - x)(1 + x)), x), slPreciseAsin(x) = atan2(x, sqrt(...)):
// 1 - x is exact near 1, so there is no cancellation; |x| > 1 gives NaN (as C; GLSL: undefined).
#ifndef SL_MATH_GLSL
#define SL_MATH_GLSL

// The smallest normal float. Below it log, log2 and pow take x as 0, as a device that flushes
// subnormals does (GLSL allows either).
#define SL_FLT_MIN 1.17549435e-38

float slPreciseAtan(float y, float x)
{
  float ax = abs(x), ay = abs(y);
  float mx = max(ax, ay), mn = min(ax, ay);
  if (!(mx > 0.0))
    return mx == 0.0 ? 0.0 : mx;  // atan(0, 0) = 0; NaN stays NaN
  precise float t, hi, lo;
  if (mn > 0.41421356237309503 * mx) {  // tan(pi/8)
    t = (mn - mx) / (mn + mx);
    hi = 0.78539818525314331;  // pi/4 = hi + lo
    lo = -2.1855695e-8;
  } else {
    t = mn / mx;
    hi = 0.0;
    lo = 0.0;
  }
  precise float z = t * t;
  precise float p = (((8.05374449538e-2 * z - 1.38776856032e-1) * z + 1.99777106478e-1) * z - 3.33329491539e-1) * z * t;
  precise float r = hi + (lo + (t + p));  // atan(mn / mx) in [0, pi/4]
  if (ay > ax)
    r = 1.5707963705062866 + (-4.3711390e-8 - r);  // pi/2 - r
  if (x < 0.0)
    r = 3.1415927410125732 + (-8.7422780e-8 - r);  // pi - r
  return y < 0.0 ? -r : r;
}

float slPreciseAtan(float yOverX) { return slPreciseAtan(yOverX, 1.0); }
float slPreciseAcos(float x) { return slPreciseAtan(sqrt((1.0 - x) * (1.0 + x)), x); }
float slPreciseAsin(float x) { return slPreciseAtan(x, sqrt((1.0 - x) * (1.0 + x))); }

// slPreciseLog2(x), slPreciseLog(x): relative precision for every x > 0 (llvmpipe's log2 has an
// absolute error of 1.5e-7, i.e. thousands of ulp near x = 1). x = m 2^e, m in [sqrt(1/2), sqrt(2)),
// log(m) = log(1 + f) = f - f^2/2 + s (f^2/2 + R(s^2)), s = f/(2 + f) (fdlibm's logf); f = m - 1 is
// exact. slPrecisePow(x, y) = exp2(y slPreciseLog2(x)): relative error about (3 + 0.7 |y log2 x|)
// ulp where llvmpipe's pow has 0.7 |y| 1.5e-7 (3e-5 for 0.997^300). Outside x > 0 finite log2 and
// log are C's (and llvmpipe's): -Inf at 0, +Inf at +Inf, NaN below 0 and at NaN; pow is what
// llvmpipe's computes (0 at x = 0, else exp2(y log2 x)); y = 1, 2, 3, 4 multiply (about 1 ulp).
float slPreciseLog2Parts(float x, out float ln)
{
  // x = m 2^e with m in [sqrt(1/2), sqrt(2)), straight from the bits of a normal x: the offset
  // moves the exponent's step from m = 1 to m = sqrt(1/2) (musl's logf). Fewer instructions than
  // frexp and its adjustment; other x take slLogSpecial.
  uint ix = floatBitsToUint(x) + (0x3f800000u - 0x3f3504f3u);
  int e = int(ix >> 23) - 0x7f;
  float m = uintBitsToFloat((ix & 0x007fffffu) + 0x3f3504f3u);
  precise float f = m - 1.0;
  precise float s = f / (2.0 + f);
  precise float z = s * s;
  precise float hfsq = 0.5 * f * f;
  precise float R = z * (0.66666662693 + z * (0.40000972152 + z * (0.28498786688 + z * 0.24279078841)));
  ln = f - (hfsq - s * (hfsq + R));  // log(m)
  return float(e);
}

// log and log2 outside x > 0 finite, as constants: a call to GLSL's log2 there would run for every
// x (llvmpipe executes both sides of a branch), a quarter of slPrecisePow's cost.
float slLogSpecial(float x)
{
  return abs(x) < SL_FLT_MIN ? uintBitsToFloat(0xff800000u) : x > 0.0 ? x : uintBitsToFloat(0x7fc00000u);
}

float slPreciseLog2(float x)
{
  float ln;
  float e = slPreciseLog2Parts(x, ln);
  return x >= SL_FLT_MIN && !isinf(x) ? e + ln * 1.44269504088896341 : slLogSpecial(x);
}

float slPreciseLog(float x)
{
  float ln;
  float e = slPreciseLog2Parts(x, ln);
  return x >= SL_FLT_MIN && !isinf(x) ? e * 0.69314718055994531 + ln : slLogSpecial(x);
}

float slPrecisePow(float x, float y)
{
  // Straight-line code, no call to GLSL's pow: llvmpipe runs both sides of every branch. Outside
  // x > 0 finite this is what llvmpipe's pow computes (0 at x = 0, else exp2(y log2 x)).
  float r = abs(x) < SL_FLT_MIN ? 0.0 : exp2(y * slPreciseLog2(x));
  float x2 = x * x;
  r = y == 1.0 ? x : r;
  r = y == 2.0 ? x2 : r;
  r = y == 3.0 ? x2 * x : r;
  r = y == 4.0 ? x2 * x2 : r;
  return r;
}

// The vector overloads of every genType function above, component by component.
#define SL_PER_COMPONENT_1(f)                                  \
  vec2 f(vec2 v) { return vec2(f(v.x), f(v.y)); }              \
  vec3 f(vec3 v) { return vec3(f(v.xy), f(v.z)); }             \
  vec4 f(vec4 v) { return vec4(f(v.xy), f(v.zw)); }
#define SL_PER_COMPONENT_2(f)                                            \
  vec2 f(vec2 x, vec2 y) { return vec2(f(x.x, y.x), f(x.y, y.y)); }      \
  vec3 f(vec3 x, vec3 y) { return vec3(f(x.xy, y.xy), f(x.z, y.z)); }    \
  vec4 f(vec4 x, vec4 y) { return vec4(f(x.xy, y.xy), f(x.zw, y.zw)); }
SL_PER_COMPONENT_1(slPreciseLog2)
SL_PER_COMPONENT_1(slPreciseLog)
SL_PER_COMPONENT_2(slPrecisePow)
SL_PER_COMPONENT_2(slPreciseAtan)
SL_PER_COMPONENT_1(slPreciseAcos)
SL_PER_COMPONENT_1(slPreciseAsin)
#undef SL_PER_COMPONENT_1
#undef SL_PER_COMPONENT_2
vec2 slPreciseAtan(vec2 v) { return slPreciseAtan(v, vec2(1.0)); }
vec3 slPreciseAtan(vec3 v) { return slPreciseAtan(v, vec3(1.0)); }
vec4 slPreciseAtan(vec4 v) { return slPreciseAtan(v, vec4(1.0)); }

// Macros, not consts: glslang emits every global const into the SPIR-V, used or not.
#define SL_PI 3.14159265358979323846
#define SL_INV_PI 0.31830988618379067154

float slSqr(float x) { return x * x; }

// v / |v|, or `fallback` as it is where v has no direction: |v|^2 at most 1e-30 (zero, or shorter
// than 1e-15) or NaN. |v| must stay below about 1.8e19, where |v|^2 overflows; an infinite
// component gives a result that is not finite.
vec3 slNormalizeOr(vec3 v, vec3 fallback)
{
  float len2 = dot(v, v);
  return len2 > 1e-30 ? v * inversesqrt(len2) : fallback;
}

// A unit vector perpendicular to N along T where T has a part perpendicular to N, else any
// perpendicular one: the shading frame's tangent in every renderer.
vec3 slTangentAlong(vec3 N, vec3 T)
{
  return slNormalizeOr(T - N * dot(N, T), abs(N.x) < 0.9 ? normalize(cross(N, vec3(1.0, 0.0, 0.0))) : vec3(0.0, 1.0, 0.0));
}

// No component is NaN or infinite.
bool slIsFinite(vec3 v) { return !any(isnan(v)) && !any(isinf(v)); }

#endif
