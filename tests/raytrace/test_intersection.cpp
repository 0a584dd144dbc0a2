// The ray tracer's closest hits, traced on the device through RayTracer::trace, against independent
// references: brute force in double precision on the CPU for small meshes, Embree (Intel's CPU ray
// tracer) for a mesh of a million triangles.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <embree3/rtcore.h>
#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include "render/ray_tracer.h"
#include "scene/builtin.h"
#include "scene/gltf.h"
#include "scene/meshes.h"
#include "testing/corpus.h"
#include "testing/gpu_fixture.h"

using namespace shadelab;

namespace {

struct Triangle {
  glm::dvec3 p0, p1, p2;
};

struct Reference {
  std::vector<Triangle> triangles;
  std::vector<glm::dvec4> spheres;  // centre, radius
};

// The world-space triangles of every instance of `scene`, and as spheres those instances of
// sphere meshes whose transform is a translation (the tests place analytic spheres that way only).
Reference referenceOf(const Scene& scene)
{
  Reference r;
  for (const Instance& inst : scene.instances) {
    const Mesh& mesh = scene.meshes[inst.mesh];
    const glm::dmat4 m(inst.transform);
    if (mesh.sphereRadius && glm::mat3(inst.transform) == glm::mat3(1.0f)) {
      r.spheres.emplace_back(glm::dvec3(m[3]), double(*mesh.sphereRadius));
      continue;
    }
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      auto p = [&](size_t k) { return glm::dvec3(m * glm::dvec4(glm::dvec3(mesh.positions[mesh.indices[t + k]]), 1.0)); };
      r.triangles.push_back({p(0), p(1), p(2)});
    }
  }
  return r;
}

struct RefHit {
  double t = -1.0;
  double edge = 1.0;                                        // the smallest barycentric of the hit (0 on an edge)
  double cosine = 1.0;                                      // |cos| between the ray and the surface's normal there
  double height = std::numeric_limits<double>::infinity();  // the triangle's smallest altitude
};

// The smallest altitude of a triangle: twice its area over its longest edge.
double altitude(const Triangle& tri)
{
  const glm::dvec3 e1 = tri.p1 - tri.p0, e2 = tri.p2 - tri.p0;
  return glm::length(glm::cross(e1, e2)) / std::max({glm::length(e1), glm::length(e2), glm::length(e2 - e1)});
}

RefHit bruteForce(const Reference& ref, const Ray& ray)
{
  const glm::dvec3 o(ray.origin), d(ray.direction);
  RefHit best;
  double tBest = ray.tMax;
  for (const Triangle& tri : ref.triangles) {
    const glm::dvec3 e1 = tri.p1 - tri.p0, e2 = tri.p2 - tri.p0;
    const glm::dvec3 pv = glm::cross(d, e2);
    const double det = glm::dot(e1, pv);
    if (det == 0.0) continue;
    const glm::dvec3 tv = o - tri.p0;
    const double u = glm::dot(tv, pv) / det;
    const glm::dvec3 qv = glm::cross(tv, e1);
    const double v = glm::dot(d, qv) / det;
    const double t = glm::dot(e2, qv) / det;
    if (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > ray.tMin && t < tBest) {
      tBest = t;
      best = {t, std::min({u, v, 1.0 - u - v}), std::abs(glm::dot(d, glm::normalize(glm::cross(e1, e2)))), altitude(tri)};
    }
  }
  for (const glm::dvec4& s : ref.spheres) {
    const glm::dvec3 f = o - glm::dvec3(s);
    const double a = glm::dot(d, d), b = glm::dot(f, d), c = glm::dot(f, f) - s.w * s.w;
    const double disc = b * b - a * c;
    if (disc < 0.0) continue;
    for (double t : {(-b - std::sqrt(disc)) / a, (-b + std::sqrt(disc)) / a})
      if (t > ray.tMin && t < tBest) {
        tBest = t;
        // How far inside the silhouette: the discriminant relative to its scale.
        best = {t, disc / (b * b + std::abs(a * c) + 1e-300), std::abs(glm::dot(glm::normalize(d), glm::normalize(f + t * d)))};
        break;
      }
  }
  return best;
}

std::vector<Ray> randomRays(const Bounds& bounds, size_t n, uint32_t seed)
{
  std::mt19937 rng(seed);
  const glm::vec3 centre = (bounds.min + bounds.max) * 0.5f, half = (bounds.max - bounds.min) * 0.5f;
  const float radius = std::max(glm::length(half), 1e-3f);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::vector<Ray> rays(n);
  for (Ray& r : rays) {
    // Half of them from inside the box, half from around it, towards anywhere in a box 1.3 times as
    // large: hits, misses and grazing rays.
    const bool inside = (&r - rays.data()) % 2 == 0;
    glm::vec3 from = centre + half * glm::vec3(unit(rng), unit(rng), unit(rng));
    if (!inside) {
      const glm::vec3 away(unit(rng), unit(rng), unit(rng));
      from = centre + 2.0f * radius * glm::normalize(away + glm::vec3(1e-6f));
    }
    const glm::vec3 to = centre + 1.3f * half * glm::vec3(unit(rng), unit(rng), unit(rng));
    r.origin = from;
    r.direction = glm::normalize(to - from + glm::vec3(1e-6f));
  }
  return rays;
}

// A hit/miss disagreement is accepted only where the ray passes within `margin` (barycentric) of an
// edge of what either side hit: there float and double rounding may each be right. Hit distances
// agree within 1e-5 relative, widened by t's condition number 1/|cos| for rays more grazing than
// |cos| = 0.1 (the device's triangles are float, transformed in float).
constexpr double kEdgeMargin = 1e-5;

// In two levels the device moves each ray into an instance's object space, rounding it by a few
// ulps of its coordinates, and intersects the mesh's triangles there: not the reference's triangles,
// which are the world-space ones rounded to float. Near an edge the two may then disagree by that
// rounding over the triangle's altitude, in barycentrics, as the device's triangle test (plane
// first, not watertight) may in one BVH near its own edges.
double transformMargin(const Ray& ray, const RefHit& h)
{
  auto largest = [](glm::dvec3 v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); };
  const glm::dvec3 o(ray.origin), d(ray.direction);
  return 16.0 * 0x1p-23 * (largest(o) + largest(o + h.t * d)) / h.height;
}

void expectSameHits(const std::vector<Ray>& rays, const std::vector<RayHit>& gpu, const std::vector<RefHit>& ref,
                    const std::string& what, bool twoLevels = false)
{
  size_t hits = 0, edgeCases = 0, failures = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const bool refHit = ref[i].t >= 0.0;
    hits += refHit;
    const double gpuEdge = std::min(
      {double(gpu[i].barycentrics.x), double(gpu[i].barycentrics.y), 1.0 - gpu[i].barycentrics.x - gpu[i].barycentrics.y});
    // A grazing ray's barycentrics move by the geometry's rounding over |cos|.
    const double grazing = refHit ? std::max(1.0, 0.1 / std::max(ref[i].cosine, 1e-6)) : 1.0;
    const double margin = kEdgeMargin * grazing + (twoLevels && refHit ? transformMargin(rays[i], ref[i]) : 0.0);
    const bool nearEdge = (refHit && ref[i].edge < margin) || (gpu[i].hit && gpuEdge < kEdgeMargin);
    const double tolerance = 1e-5 * std::max(1.0, ref[i].t) * std::max(1.0, 0.1 / std::max(ref[i].cosine, 1e-6));
    const bool same = refHit == gpu[i].hit && (!refHit || std::abs(gpu[i].t - ref[i].t) <= tolerance);
    if (same) continue;
    if (nearEdge) {
      ++edgeCases;
      continue;
    }
    if (++failures <= 5)
      ADD_FAILURE() << what << ": ray " << i << " from (" << rays[i].origin.x << ", " << rays[i].origin.y << ", "
                    << rays[i].origin.z << "): device " << (gpu[i].hit ? "hit at t = " + std::to_string(gpu[i].t) : "miss")
                    << ", reference " << (refHit ? "hit at t = " + std::to_string(ref[i].t) : "miss") << " (|cos| "
                    << ref[i].cosine << ", edge " << ref[i].edge << ")";
  }
  EXPECT_EQ(failures, 0u) << what;
  // The rays test something: many hit, many miss, and edge cases stay rare.
  EXPECT_GT(hits, rays.size() / 50) << what;
  EXPECT_LT(hits, rays.size() - rays.size() / 50) << what;
  EXPECT_LE(edgeCases, rays.size() / 10000 + 2) << what;
}

class Intersection : public shadelab::testing::GpuTest {
protected:
  // Returns whether the tracer tested every primitive without its BVH (RayTracer::tracesDirectly).
  bool compareWithBruteForce(const Scene& scene, size_t rayCount, const std::string& what,
                             Instancing instancing = Instancing::Auto)
  {
    RayTracer tracer(ctx(), SL_RAY_DIRECT_MAX, instancing);
    tracer.setScene(scene, resolveModel("lambert"),
                    std::vector<ParamValues>(scene.instances.size(), defaultValues(resolveModel("lambert"))));
    const std::vector<Ray> rays = randomRays(scene.worldBounds(), rayCount, 7);
    const std::vector<RayHit> gpu = tracer.trace(rays);
    const Reference ref = referenceOf(scene);
    std::vector<RefHit> expected(rays.size());
    tbb::parallel_for(size_t(0), rays.size(), [&](size_t i) { expected[i] = bruteForce(ref, rays[i]); });
    expectSameHits(rays, gpu, expected, what, tracer.rayScene().instanced());
    return tracer.tracesDirectly();
  }
};

// Spheres as triangles (a non-uniform scale) and as analytic spheres (translations), and a soup of
// random, interpenetrating triangles.
Scene generatedScene()
{
  Scene s;
  s.materials.push_back(Material{});
  s.meshes.push_back(makeSphere(0.5f, 12));
  Mesh soup;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> pos(-2.0f, 2.0f), jitter(-0.4f, 0.4f);
  for (uint32_t i = 0; i < 2000; ++i) {
    const glm::vec3 c(pos(rng), pos(rng), pos(rng));
    for (int k = 0; k < 3; ++k) {
      soup.positions.push_back(c + glm::vec3(jitter(rng), jitter(rng), jitter(rng)));
      soup.normals.push_back(glm::vec3(0.0f, 0.0f, 1.0f));
      soup.indices.push_back(uint32_t(soup.indices.size()));
    }
  }
  s.meshes.push_back(soup);
  for (int i = 0; i < 6; ++i) {
    Instance inst;
    inst.mesh = 0;
    inst.transform = glm::translate(glm::mat4(1.0f), glm::vec3(float(i) - 2.5f, 1.5f, 0.0f));
    if (i % 2) inst.transform = glm::scale(inst.transform, glm::vec3(1.0f, 1.6f, 0.7f));
    if (i == 5) inst.transform = glm::scale(inst.transform, glm::vec3(-1.0f, 1.0f, 1.0f));  // mirrored
    s.instances.push_back(inst);
  }
  s.instances.push_back(Instance{.mesh = 1});
  return s;
}

}  // namespace

TEST_F(Intersection, GeneratedMeshesAndSpheresMatchBruteForce)
{
  EXPECT_FALSE(compareWithBruteForce(generatedScene(), 100000, "generated scene")) << "traced through its BVH";
}

// The same scene in two levels: the spheres in the world record, the ellipsoids (one mirrored)
// records of one mesh, the soup a record of its own.
TEST_F(Intersection, GeneratedMeshesAndSpheresInTwoLevelsMatchBruteForce)
{
  EXPECT_FALSE(compareWithBruteForce(generatedScene(), 100000, "generated scene, two levels", Instancing::On));
}

// Analytic spheres alone, more than SL_RAY_DIRECT_MAX: a BVH whose leaves test spheres only.
TEST_F(Intersection, ManySpheresAloneThroughTheBvhMatchBruteForce)
{
  Scene s;
  s.materials.push_back(Material{});
  s.meshes.push_back(makeSphere(0.3f, 8));
  for (int x = 0; x < 5; ++x)
    for (int y = 0; y < 5; ++y)
      for (int z = 0; z < 4; ++z)
        s.instances.push_back(
          Instance{.mesh = 0, .transform = glm::translate(glm::mat4(1.0f), glm::vec3(float(x), float(y), float(z)) * 0.8f)});
  ASSERT_GT(s.instances.size(), size_t(SL_RAY_DIRECT_MAX));
  EXPECT_FALSE(compareWithBruteForce(s, 100000, "100 analytic spheres")) << "traced through its BVH";
}

// Up to SL_RAY_DIRECT_MAX primitives every ray tests every one, without the BVH: the default
// scene's 25 analytic spheres and back plane, and 30 random triangles through them.
TEST_F(Intersection, ASmallSceneWithoutItsBvhMatchesBruteForce)
{
  Scene s = makeDefaultScene();
  Mesh soup;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> pos(-2.5f, 2.5f), jitter(-0.6f, 0.6f);
  for (uint32_t i = 0; i < 30; ++i) {
    const glm::vec3 c(pos(rng), pos(rng), 0.5f * pos(rng));
    for (int k = 0; k < 3; ++k) {
      soup.positions.push_back(c + glm::vec3(jitter(rng), jitter(rng), jitter(rng)));
      soup.normals.push_back(glm::vec3(0.0f, 0.0f, 1.0f));
      soup.indices.push_back(uint32_t(soup.indices.size()));
    }
  }
  s.meshes.push_back(soup);
  s.instances.push_back(Instance{.mesh = uint32_t(s.meshes.size() - 1), .material = 0});
  ASSERT_LE(25 + 2 + 30, SL_RAY_DIRECT_MAX);
  EXPECT_TRUE(compareWithBruteForce(s, 100000, "default scene and 30 triangles")) << "traced without a BVH";
}

TEST_F(Intersection, CorpusMeshesMatchBruteForce)
{
  const auto corpus = shadelab::testing::corpusDir();
  if (!corpus) GTEST_SKIP() << "no corpus (../shared/corpus or SHADELAB_CORPUS)";
  size_t tested = 0;
  for (const char* name : {"Box.gltf", "BoxTextured.gltf", "SimpleMeshes.gltf", "MeshPrimitiveModes.gltf", "Triangle.gltf"}) {
    const auto path = *corpus / "gltf" / "samples" / name;
    if (!std::filesystem::exists(path)) continue;
    compareWithBruteForce(loadGltf(path.string()), 100000, name);
    ++tested;
  }
  if (tested == 0) GTEST_SKIP() << "no glTF samples in " << corpus->string();
}

TEST_F(Intersection, AMillionTrianglesMatchEmbree)
{
  // 400 ellipsoids (a non-uniform scale keeps them triangles) of 2600 triangles each, turned at random.
  Scene scene;
  scene.materials.push_back(Material{});
  scene.meshes.push_back(makeSphere(0.4f, 26));
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> angle(0.0f, 6.2831853f);
  for (int i = 0; i < 400; ++i) {
    glm::mat4 m = glm::translate(glm::mat4(1.0f), glm::vec3(float(i % 20) - 9.5f, float(i / 20) - 9.5f, 0.3f * float(i % 7)));
    m = glm::rotate(m, angle(rng), glm::normalize(glm::vec3(0.3f, 1.0f, 0.5f)));
    scene.instances.push_back(Instance{.mesh = 0, .transform = glm::scale(m, glm::vec3(1.3f, 0.8f, 1.0f))});
  }
  const Reference ref = referenceOf(scene);
  ASSERT_GE(ref.triangles.size(), 1000000u);

  RTCDevice device = rtcNewDevice(nullptr);
  ASSERT_NE(device, nullptr);
  RTCScene rtc = rtcNewScene(device);
  rtcSetSceneFlags(rtc, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(rtc, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(
    rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), ref.triangles.size() * 3));
  auto* idx = static_cast<unsigned*>(
    rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), ref.triangles.size()));
  for (size_t t = 0; t < ref.triangles.size(); ++t) {
    const glm::dvec3 p[3] = {ref.triangles[t].p0, ref.triangles[t].p1, ref.triangles[t].p2};
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < 3; ++c)
        v[(t * 3 + size_t(k)) * 3 + size_t(c)] = float(p[k][c]);
      idx[t * 3 + size_t(k)] = unsigned(t * 3 + size_t(k));
    }
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(rtc, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(rtc);

  const std::vector<Ray> rays = randomRays(scene.worldBounds(), 100000, 5);
  std::vector<RefHit> expected(rays.size());
  tbb::parallel_for(size_t(0), rays.size(), [&](size_t i) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh{};
    rh.ray.org_x = rays[i].origin.x;
    rh.ray.org_y = rays[i].origin.y;
    rh.ray.org_z = rays[i].origin.z;
    rh.ray.dir_x = rays[i].direction.x;
    rh.ray.dir_y = rays[i].direction.y;
    rh.ray.dir_z = rays[i].direction.z;
    rh.ray.tnear = rays[i].tMin;
    rh.ray.tfar = rays[i].tMax;
    rh.ray.mask = 0xffffffffu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(rtc, &context, &rh);
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID)
      expected[i] = {
        double(rh.ray.tfar), std::min({double(rh.hit.u), double(rh.hit.v), 1.0 - rh.hit.u - rh.hit.v}),
        std::abs(glm::dot(glm::dvec3(rays[i].direction), glm::normalize(glm::dvec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z)))),
        altitude(ref.triangles[rh.hit.primID])};
  });
  rtcReleaseScene(rtc);
  rtcReleaseDevice(device);
  // Flattened into world space (by default: 1.04M triangles are too few to pay), and in two levels:
  // 400 records of one mesh.
  const BrdfModel& lambert = resolveModel("lambert");
  for (Instancing instancing : {Instancing::Auto, Instancing::On}) {
    RayTracer tracer(ctx(), SL_RAY_DIRECT_MAX, instancing);
    tracer.setScene(scene, lambert, std::vector<ParamValues>(scene.instances.size(), defaultValues(lambert)));
    const RayScene& rs = tracer.rayScene();
    EXPECT_EQ(rs.spheres, 0u);
    EXPECT_EQ(rs.triangles, ref.triangles.size());
    const bool flat = instancing == Instancing::Auto;
    EXPECT_EQ(rs.records.size(), flat ? 0u : 400u);
    EXPECT_EQ(rs.storedTriangles, flat ? ref.triangles.size() : ref.triangles.size() / 400);
    expectSameHits(rays, tracer.trace(rays), expected, flat ? "1M triangles" : "1M triangles, two levels", !flat);
  }
}
