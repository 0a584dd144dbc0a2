// A lighting model: parameters plus GLSL defining vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y),
// read from BRDF Explorer's .brdf format. Built-in models (shaders/brdf/*.brdf) and user files take
// this one road.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

namespace shadelab {

struct MerlTable;

enum class ParamType { Float, Bool, Color };

struct BrdfParam {
  std::string name;
  ParamType type = ParamType::Float;
  glm::vec3 defaultValue{0.0f};  // float and bool in x
  float min = 0.0f, max = 1.0f;  // float only
  std::string description;       // the line's trailing "# ..." comment, without a "{map}" tag
  std::string map;               // the "{map}" tag: which glTF material quantity sets it (docs/brdfs.md)
  int line = 0;
};

struct BrdfModel {
  std::string name;  // what a user types: "blinn-phong", or the file's stem
  std::string file;  // shown in messages: "brdf/blinn-phong.brdf" (embedded) or the user's path
  bool builtin = false;
  std::string summary;  // the first comment line of the file
  std::vector<BrdfParam> params;
  std::string shader;              // the GLSL between ::begin shader and ::end shader
  int shaderLine = 0;              // line of the file where `shader` starts
  std::vector<std::string> notes;  // e.g. skipped sections, for the CLI to print
  // Whether the code names BRDF's tangent X or bitangent Y anywhere but in the definition's
  // parameter list: a model that does not, the raster pipelines give no tangent frame (lavapipe
  // interpolates every varying a fragment shader declares).
  bool readsTangentFrame = true;
  // A measured model's table (brdf/merl.h), shared by the model's copies; null for an analytic
  // model. Its GLSL is the table's lookup (shaders/brdf/merl.glsl), not `shader`.
  std::shared_ptr<const MerlTable> measured;

  // Index of the parameter called `name`, or -1.
  int find(std::string_view paramName) const;
};

// Parses .brdf text. Throws Error "file:line: what is wrong" for: a first line other than
// "analytic", an unknown section, a malformed parameter line, a default outside [min, max], a
// duplicate name, no shader section or no `vec3 BRDF(vec3, vec3, vec3, vec3, vec3)`.
BrdfModel parseBrdf(std::string_view text, const std::string& file, const std::string& name);

// Reads and parses a .brdf file; throws Error when it cannot be read or parsed.
BrdfModel loadBrdfFile(const std::filesystem::path& path);

// Every built-in model, sorted by name (parsed once from the embedded shaders/brdf/*.brdf).
const std::vector<BrdfModel>& builtinModels();

// A built-in name, a path to a .brdf file or to a MERL .binary file (brdf/merl.h). Throws
// UsageError listing the known names when `spec` is none of them, Error when the file is bad.
BrdfModel resolveModel(const std::string& spec);

// Parameter values: one vec4 slot per parameter, in declaration order (the GPU layout as well).
using ParamValues = std::vector<glm::vec4>;

ParamValues defaultValues(const BrdfModel& model);

// Sets one parameter from text ("0.5", "1", "true", "0.8,0.2,0.1" or one number for a colour).
// Throws UsageError naming the parameter: unknown, not a number, or outside [min, max].
void setParam(const BrdfModel& model, ParamValues& values, const std::string& name, const std::string& text);

// Parses "name=value" and calls setParam; throws UsageError on a malformed assignment.
void applyParamAssignment(const BrdfModel& model, ParamValues& values, const std::string& assignment);

std::string toString(ParamType type);

}  // namespace shadelab
