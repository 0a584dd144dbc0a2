#include "brdf/model_glsl.h"

#include <algorithm>
#include <cstdio>

#include "brdf/compat.h"
#include "common/material_map.h"
#include "scene/scene.h"

namespace shadelab {

uint32_t mapTagId(std::string_view tag)
{
#define SL_MAP_ENTRY(tag, id) {#tag, id},
  static const std::pair<std::string_view, uint32_t> tags[] = {SL_MAP_TAGS(SL_MAP_ENTRY)};
#undef SL_MAP_ENTRY
  for (const auto& [name, id] : tags)
    if (name == tag) return id;
  return SL_MAP_NONE;
}

ParamValues materialMappedValues(const BrdfModel& model)
{
  ParamValues values = defaultValues(model);
  for (size_t i = 0; i < model.params.size(); ++i)
    values[i].w = float(mapTagId(model.params[i].map));
  return values;
}

std::vector<ParamValues> instanceParams(const Scene& scene, const BrdfModel& model, const std::vector<std::string>& assignments)
{
  // Every instance starts alike: tagged parameters follow each one's material on the device.
  ParamValues values = materialMappedValues(model);
  for (const std::string& a : assignments)
    applyParamAssignment(model, values, a);
  return std::vector<ParamValues>(scene.instances.size(), values);
}

std::string brdfModelGlsl(const BrdfModel& model, ModelMath math)
{
  // The compatibility rewrites first: a parameter they rename is declared under its new name. A
  // measured model has no code of its own to rewrite.
  const BrdfCompat compat = model.measured ? BrdfCompat{} : brdfCompat(model);
  std::string s = "// Generated from " + model.file + ": parameters as plain globals, then the model's code.\n";
  s += "#include \"common/material_map.glsl\"\n";
  if (!compat.loopLines.empty()) s += "#include \"common/loop_guard.glsl\"\n";
  // Raster pipelines bind the draw's set as a uniform buffer (llvmpipe reads those once per draw);
  // the evaluation pipelines index a storage buffer of sets per invocation.
  // The ray tracer reads them as texels (SL_BRDF_PARAMS_TEXELS): llvmpipe fetches a texel for all
  // lanes in one call, where it loads a storage buffer component by component.
  s += "#if defined(SL_BRDF_PARAMS_UNIFORM)\n";
  s += "layout(std140, set = 0, binding = SL_BINDING_BRDF_PARAMS) uniform SlBrdfParamBlock { vec4 slBrdfParams[" +
       std::to_string(std::max<size_t>(model.params.size(), 1)) + "]; };\n";
  s += "vec4 slBrdfParam(uint i) { return slBrdfParams[i]; }\n";
  s += "#elif defined(SL_BRDF_PARAMS_TEXELS)\n";
  s += "layout(set = 0, binding = SL_BINDING_BRDF_PARAMS) uniform samplerBuffer slBrdfParamTexels;\n";
  s += "vec4 slBrdfParam(uint i) { return texelFetch(slBrdfParamTexels, int(i)); }\n";
  s += "#else\n";
  s += "layout(std430, set = 0, binding = SL_BINDING_BRDF_PARAMS) readonly buffer SlBrdfParamBlock { vec4 slBrdfParams[]; };\n";
  s += "vec4 slBrdfParam(uint i) { return slBrdfParams[i]; }\n";
  s += "#endif\n";
  // A slot's w names the material quantity that sets it (a {map} tag id), 0 for its fixed value.
  // The raster pipelines also give each slot's tag as a specialisation constant, so the mapping
  // compiles to what that tag needs (llvmpipe executes both sides of every branch whose condition
  // is not a constant): SL_MAP_PER_INSTANCE where instances differ, SL_MAP_BAKED where every instance
  // has the same fixed value, which is then a constant too (SL_SPEC_PARAM_VALUES + 3 i + k). The
  // evaluation pipelines never map and keep the default, 0.
  s +=
    "vec3 slParam(vec4 v, uint tag, vec3 baked) { if (tag == SL_MAP_BAKED) return baked; "
    "if (tag == SL_MAP_PER_INSTANCE) tag = uint(v.w); return tag != SL_MAP_NONE ? slMaterialValue(tag) : v.xyz; }\n";
  for (size_t i = 0; i < model.params.size(); ++i) {
    const std::string n = std::to_string(i);
    s += "layout(constant_id = SL_SPEC_PARAM_TAGS + " + n + ") const uint slParamTag" + n + " = 0u;\n";
    for (int k = 0; k < 3; ++k)
      s += "layout(constant_id = SL_SPEC_PARAM_VALUES + " + std::to_string(3 * i + size_t(k)) + ") const float slParamValue" + n +
           "_" + std::to_string(k) + " = 0.0;\n";
  }
  std::string load = "void slLoadBrdfParams(uint base)\n{\n";
  auto number = [](float f) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.9g", double(f));
    std::string t = buf;
    return t.find_first_of(".eE") == std::string::npos ? t + ".0" : t;
  };
  for (size_t i = 0; i < model.params.size(); ++i) {
    const BrdfParam& p = model.params[i];
    const std::string name = compat.compiledName(p.name);
    const std::string n = std::to_string(i);
    const std::string slot = "slParam(slBrdfParam(base + " + n + "u), slParamTag" + n + ", vec3(slParamValue" + n +
                             "_0, slParamValue" + n + "_1, slParamValue" + n + "_2))";
    switch (p.type) {
      case ParamType::Float:
        s += "float " + name + ";\n";
        load += "  " + name + " = clamp(" + slot + ".x, " + number(p.min) + ", " + number(p.max) + ");\n";
        break;
      case ParamType::Bool:
        s += "bool " + name + ";\n";
        load += "  " + name + " = " + slot + ".x != 0.0;\n";
        break;
      case ParamType::Color:
        s += "vec3 " + name + ";\n";
        load += "  " + name + " = " + slot + ";\n";
        break;
    }
  }
  if (model.params.empty()) load += "  // no parameters\n";
  s += load + "}\n";
  // A measured model (brdf/merl.h) is its table's lookup: no user code, so no #line, rewrites or
  // loop guard; always shadelab's precise atan.
  if (model.measured) {
    s += "#include \"brdf/merl.glsl\"\n";
    s += "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return slMerlBrdf(L, V, N, X); }\n";
    return s;
  }
  // The model's code under #line, so glslang's messages name the .brdf file and line.
  const bool precise = math == ModelMath::Precise;
  s += compat.prologue(precise);
  if (!compat.loopLines.empty()) s += "#define BRDF slUserBrdf\n";
  s += "#line " + std::to_string(model.shaderLine) + " \"" + model.file + "\"\n";
  s += compat.shader;
  if (!compat.shader.empty() && compat.shader.back() != '\n') s += "\n";
  s += compat.epilogue(precise);
  // The loop guard reports after each call (common/loop_guard.glsl).
  if (!compat.loopLines.empty())
    s +=
      "#undef BRDF\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n  vec3 f = slUserBrdf(L, V, N, X, Y);\n"
      "  slBrdfLoopReport();\n  return f;\n}\n";
  return s;
}

}  // namespace shadelab
