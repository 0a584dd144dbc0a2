#include "render/gpu_scene.h"

#include "common/shared_layout.h"
#include "error.h"

namespace shadelab {

static_assert(sizeof(Vertex) == SL_VERTEX_FLOATS * sizeof(float), "the shaders pull vertices as 16 floats");

std::vector<ParamValues> instanceParams(const Scene& scene, const BrdfModel& model, const std::vector<std::string>& assignments)
{
  std::vector<ParamValues> perInstance;
  for (const Instance& inst : scene.instances) {
    const Material* m = scene.materialOf(inst);
    ParamValues v = m ? valuesForMaterial(model, *m) : defaultValues(model);
    for (const std::string& a : assignments)
      applyParamAssignment(model, v, a);
    perInstance.push_back(std::move(v));
  }
  return perInstance;
}

GpuScene uploadScene(const Context& ctx, const Scene& scene, const std::vector<ParamValues>& perInstance)
{
  if (perInstance.size() != scene.instances.size())
    throw Error("uploadScene: " + std::to_string(perInstance.size()) + " parameter sets for " +
                std::to_string(scene.instances.size()) + " instances");
  GpuScene g;
  std::vector<Vertex> vertices;
  std::vector<uint32_t> indices;
  std::vector<gpu::GpuFace> faces;
  for (const Mesh& mesh : scene.meshes) {
    GpuMeshRange r;
    r.firstIndex = uint32_t(indices.size());
    r.indexCount = uint32_t(mesh.indices.size());
    r.vertexOffset = int32_t(vertices.size());
    r.firstFace = uint32_t(faces.size());
    vertices.insert(vertices.end(), mesh.vertices.begin(), mesh.vertices.end());
    indices.insert(indices.end(), mesh.indices.begin(), mesh.indices.end());
    for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
      const glm::vec3 a = mesh.vertices[mesh.indices[i]].position, b = mesh.vertices[mesh.indices[i + 1]].position,
                      c = mesh.vertices[mesh.indices[i + 2]].position;
      const glm::vec3 n = glm::cross(b - a, c - a);
      const float len = glm::length(n);
      faces.push_back({glm::vec4((a + b + c) / 3.0f, 1.0f), glm::vec4(len > 0.0f ? n / len : glm::vec3(0, 0, 1), 0.0f)});
    }
    g.meshes.push_back(r);
  }

  std::vector<gpu::GpuInstance> instances;
  std::vector<glm::vec4> params;
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    const Instance& inst = scene.instances[i];
    const Mesh& mesh = scene.meshes[inst.mesh];
    const Material* mat = scene.materialOf(inst);
    gpu::GpuInstance gi{};
    gi.objectToWorld = inst.transform;
    gi.normalToWorld = glm::mat4(glm::transpose(glm::inverse(glm::mat3(inst.transform))));
    gi.baseColor = mat ? mat->baseColor : glm::vec4(1.0f);
    gi.emissive = glm::vec4(mat ? mat->emissive : glm::vec3(0.0f), 0.0f);
    gi.ambient = glm::vec4(mat ? mat->ambient : glm::vec3(0.0f), 0.0f);
    gi.indices = glm::uvec4(uint32_t(params.size()), g.meshes[inst.mesh].firstFace, 0, 0);
    params.insert(params.end(), perInstance[i].begin(), perInstance[i].end());
    instances.push_back(gi);
    g.instanceMesh.push_back(inst.mesh);
    g.instanceDoubleSided.push_back(mat ? mat->doubleSided : false);
    g.triangleCount += mesh.indices.size() / 3;
  }

  std::vector<gpu::GpuLight> lights;
  for (const Light& l : scene.lights) {
    gpu::GpuLight gl{};
    const int type = l.type == Light::Type::Directional ? LIGHT_DIRECTIONAL : l.type == Light::Type::Point ? LIGHT_POINT : LIGHT_SPOT;
    gl.positionType = glm::vec4(l.position, float(type));
    gl.directionRange = glm::vec4(glm::normalize(l.direction), l.range.value_or(0.0f));
    gl.radiance = glm::vec4(l.color * l.intensity, 0.0f);
    const float cosOuter = std::cos(l.outerConeAngle), cosInner = std::cos(l.innerConeAngle);
    gl.cone = glm::vec4(cosOuter, 1.0f / std::max(cosInner - cosOuter, 1e-4f), 0.0f, 0.0f);
    lights.push_back(gl);
  }
  g.lightCount = uint32_t(lights.size());

  using U = vk::BufferUsageFlagBits;
  g.vertices = createBufferWith<Vertex>(ctx, vertices, U::eVertexBuffer | U::eStorageBuffer);
  g.indices = createBufferWith<uint32_t>(ctx, indices, U::eIndexBuffer | U::eStorageBuffer);
  g.faces = createBufferWith<gpu::GpuFace>(ctx, faces, U::eStorageBuffer);
  g.instances = createBufferWith<gpu::GpuInstance>(ctx, instances, U::eStorageBuffer);
  g.lights = createBufferWith<gpu::GpuLight>(ctx, lights, U::eStorageBuffer);
  g.brdfParams = createBufferWith<glm::vec4>(ctx, params, U::eStorageBuffer);
  return g;
}

}  // namespace shadelab
