// Compatibility of BRDF Explorer's GLSL (written for desktop OpenGL 4.1) with glslang compiling
// GLSL 4.60 for Vulkan: the model's code compiles unchanged, and every error still points at the
// line of the .brdf file (docs/brdf-files.md, "Compatibility").
//
// What glslang 4.60/Vulkan does differently from a GL 4.1 driver, and what is done about it:
//  - Implicit int -> float (and int -> uint, uint -> float) conversions: glslang accepts every one
//    GLSL 4.x defines (literals, arguments of user and built-in functions, ?:, compound
//    assignment); nothing is rewritten. tests/brdf_files pins this down.
//  - A user function with the name and parameter types of a built-in (BRDF Explorer's phong.brdf
//    defines its own vec3 reflect(vec3, vec3), which is not GLSL's reflect): GL lets it hide the
//    built-in, glslang for Vulkan rejects it ("overloaded functions must have the same parameter
//    precision qualifiers", KhronosGroup/glslang#2983). Such names are renamed for the model's code
//    with `#define NAME sl_user_NAME` before it and `#undef NAME` after it; which definitions
//    collide is asked of glslang itself (a one-line probe, cached).
//  - Global variables and parameters named like a built-in function (`float step;`): legal in
//    both, but they would hide the built-in from shadelab's code that follows; renamed the same way.
//  - Identifiers that are keywords in GLSL 4.60 or GL_KHR_vulkan_glsl but plain names in GLSL 4.10
//    (buffer, sampler, texture2D, readonly, ...): renamed the same way.
//  - A `#version` line in the model's code (it may only come first): blanked, the line kept.
//  - Precision: acos, asin, atan, log, log2 and pow are compiled as slPreciseAcos, ... (shaders/
//    common/math.glsl, a few ulp) with `#define acos slPreciseAcos` before the code and `#undef`
//    after: GLSL leaves their precision to the implementation, and llvmpipe's acos and asin are off
//    by up to 1.6e-4 and 3.9e-4 rad, its log2 by thousands of ulp near 1 (docs/brdf-files.md,
//    "Precision"). A name the model declares itself is the model's (renamed as above, or its own
//    macro).
//  - Loops: lavapipe silently ends an invocation's loops after 65535 iterations, all together. Every
//    for, while and do-while of the model's code gets slBrdfLoopGuard(K) first in its condition
//    (shaders/common/loop_guard.glsl), which ends them at a bound and reports it; loopLines[K] is
//    loop K's line. Loops inside a #define are not rewritten.
// Parameters are plain globals declared under their compiled names (brdfModelGlsl). No rewrite
// adds or removes a line.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace shadelab {

struct BrdfModel;

struct BrdfCompat {
  std::vector<std::string> renamed;  // identifiers compiled as sl_user_NAME, sorted
  std::vector<std::string> precise;  // built-in functions the code calls, compiled as shadelab's precise ones, sorted
  std::vector<std::string> notes;    // one line per rewrite, "file:line: ..." where it has a line
  std::vector<int> loopLines;        // line in the .brdf file of each guarded loop, by guard id
  std::string shader;                // the model's code as it is compiled (same number of lines)

  // `name` as the compiled GLSL spells it: sl_user_NAME where renamed, else itself.
  std::string compiledName(const std::string& name) const;
  // What goes before the model's code (#define NAME sl_user_NAME, and #define acos slPreciseAcos,
  // ... where `preciseMath`) and after it (the #undefs), so the #defines never reach shadelab's code.
  std::string prologue(bool preciseMath) const;
  std::string epilogue(bool preciseMath) const;
};

// What the model's code needs (built-in models come through here as well; they need nothing).
// brdfModelGlsl (brdf/model_glsl.h) puts it together with the parameter block.
BrdfCompat brdfCompat(const BrdfModel& model);

// GLSL 4.10 keywords and reserved words (what BRDF Explorer's own compiler rejects as a name);
// parseBrdf refuses them as parameter names.
bool isGlsl410Keyword(std::string_view word);

// Keywords of GLSL 4.60 / GL_KHR_vulkan_glsl that GLSL 4.10 allows as names (renamed).
bool isVulkanOnlyKeyword(std::string_view word);

// Names of GLSL 4.60 built-in functions.
bool isGlslBuiltinFunction(std::string_view word);

}  // namespace shadelab
