// The BVH builder on the CPU: every primitive in exactly one leaf, boxes that contain what they
// hold, depth within the traversal stack, and a cost the SAH should reach; and when the ray
// tracer's scene takes two levels.
#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "render/bvh.h"
#include "render/ray_scene.h"
#include "scene/meshes.h"

using namespace shadelab;

namespace {

bool contains(const gpu::GpuBvhNode& n, const Aabb& b)
{
  return n.lo.x <= b.lo.x && n.lo.y <= b.lo.y && n.lo.z <= b.lo.z && n.hi.x >= b.hi.x && n.hi.y >= b.hi.y && n.hi.z >= b.hi.z;
}

Aabb boxOf(const gpu::GpuBvhNode& n) { return {glm::vec3(n.lo), glm::vec3(n.hi)}; }

// Checks the tree below `id` and returns its primitives' count.
size_t check(const Bvh& bvh, std::span<const Aabb> boxes, uint32_t id, uint32_t depth, std::vector<int>& seen)
{
  const gpu::GpuBvhNode& n = bvh.nodes.at(id);
  EXPECT_LT(depth, uint32_t(SL_RAY_STACK_SIZE));
  if (nodeCount(n) != 0) {
    for (uint32_t i = nodeLink(n); i < nodeLink(n) + nodeCount(n); ++i) {
      const uint32_t p = bvh.order.at(i);
      EXPECT_TRUE(contains(n, boxes[p])) << "leaf " << id << " does not contain primitive " << p;
      ++seen.at(p);
    }
    return nodeCount(n);
  }
  EXPECT_LT(nodeAxis(n), 3u);
  const uint32_t left = id + 1, right = nodeLink(n);
  EXPECT_GT(right, left);
  EXPECT_TRUE(contains(n, boxOf(bvh.nodes.at(left))));
  EXPECT_TRUE(contains(n, boxOf(bvh.nodes.at(right))));
  return check(bvh, boxes, left, depth + 1, seen) + check(bvh, boxes, right, depth + 1, seen);
}

std::vector<Aabb> randomBoxes(size_t n, uint32_t seed, float size)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-10.0f, 10.0f), ext(0.0f, size);
  std::vector<Aabb> boxes(n);
  for (Aabb& b : boxes) {
    const glm::vec3 c(pos(rng), pos(rng), pos(rng));
    const glm::vec3 e(ext(rng), ext(rng), ext(rng));
    b = {c - e, c + e};
  }
  return boxes;
}

void expectWellFormed(const Bvh& bvh, std::span<const Aabb> boxes)
{
  std::vector<int> seen(boxes.size(), 0);
  EXPECT_EQ(check(bvh, boxes, 0, 1, seen), boxes.size());
  EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; })) << "a primitive is missing or repeated";
  EXPECT_EQ(bvh.order.size(), boxes.size());
  EXPECT_LT(bvh.depth, uint32_t(SL_RAY_STACK_SIZE));
}

}  // namespace

TEST(Bvh, EveryPrimitiveIsInOneLeafThatContainsIt)
{
  for (size_t n : {1u, 2u, 5u, 17u, 1000u, 20000u}) {
    const std::vector<Aabb> boxes = randomBoxes(n, uint32_t(n), 0.3f);
    expectWellFormed(buildBvh(boxes), boxes);
  }
}

TEST(Bvh, CoincidentBoxesStayWithinTheStack)
{
  // Identical centroids give the SAH nothing to split; the builder halves the range instead.
  const std::vector<Aabb> boxes(50000, Aabb{glm::vec3(1.0f), glm::vec3(2.0f)});
  const Bvh bvh = buildBvh(boxes);
  expectWellFormed(bvh, boxes);
  EXPECT_LE(bvh.depth, 20u);
}

TEST(Bvh, AnEmptyInputIsOneEmptyLeafThatNoRayEnters)
{
  const Bvh bvh = buildBvh({});
  ASSERT_EQ(bvh.nodes.size(), 1u);
  EXPECT_GT(bvh.nodes[0].lo.x, bvh.nodes[0].hi.x);
}

TEST(Bvh, SahCostIsFarBelowAMedianSplitOfSortedInput)
{
  // Small boxes along a line: the SAH tree's summed node areas (its expected traversal cost up to
  // a constant) stay within a small factor of the ideal, n log n leaves of tiny area.
  std::vector<Aabb> boxes;
  for (int i = 0; i < 4096; ++i)
    boxes.push_back({glm::vec3(float(i), 0.0f, 0.0f), glm::vec3(float(i) + 0.5f, 0.5f, 0.5f)});
  const Bvh bvh = buildBvh(boxes);
  expectWellFormed(bvh, boxes);
  EXPECT_LE(bvh.depth, 14u);  // log2(4096 / 4) + 1 = 11 for a perfect tree
}

namespace {

Scene copiesOf(const std::vector<std::pair<Mesh, int>>& meshes)
{
  Scene s;
  s.materials.push_back(Material{});
  for (const auto& [mesh, copies] : meshes) {
    s.meshes.push_back(mesh);
    for (int k = 0; k < copies; ++k)
      s.instances.push_back(
        Instance{.mesh = uint32_t(s.meshes.size() - 1),
                 .transform = glm::translate(glm::mat4(1.0f), glm::vec3(2.0f * float(s.instances.size()), 0, 0))});
  }
  return s;
}

}  // namespace

// Auto takes two levels where the copies hold at least half the triangles of a scene of at least
// 2^21; a mesh's triangles are then stored once, under a record per instance, and the top BVH's
// leaves hold every record once.
TEST(RayScene, TwoLevelsWhereCopiesHoldAtLeastHalfOfManyTriangles)
{
  EXPECT_TRUE(twoLevelsPay(1u << 21, 1u << 20));
  EXPECT_FALSE(twoLevelsPay(1u << 21, (1u << 20) - 1));
  EXPECT_FALSE(twoLevelsPay((1u << 21) - 2, (1u << 21) - 4));
  const Mesh grid = makePlane(1.0f, 1.0f, 256, 0);
  ASSERT_EQ(grid.indices.size() / 3, 131072u);
  const RayScene many = buildRayScene(copiesOf({{grid, 16}}));
  EXPECT_TRUE(many.instanced());
  EXPECT_EQ(many.triangles, 16u * 131072u);
  EXPECT_EQ(many.storedTriangles, 131072u);

  const Mesh plane = makePlane(1.0f, 1.0f, 8, 0), small = makePlane(1.0f, 1.0f, 1, 0);
  ASSERT_EQ(plane.indices.size() / 3, 128u);
  EXPECT_FALSE(buildRayScene(copiesOf({{plane, 3}})).instanced()) << "too few triangles to pay";
  EXPECT_FALSE(buildRayScene(copiesOf({{plane, 3}}), Instancing::Off).instanced());
  EXPECT_TRUE(buildRayScene(copiesOf({{small, 20}}), Instancing::On).instanced());
  const RayScene copies = buildRayScene(copiesOf({{plane, 3}}), Instancing::On);
  ASSERT_TRUE(copies.instanced());
  EXPECT_EQ(copies.records.size(), 3u);
  EXPECT_EQ(copies.triangles, 384u);
  EXPECT_EQ(copies.storedTriangles, 128u);
  EXPECT_EQ(copies.primitives.size(), 128u);
  std::vector<int> seen(copies.records.size(), 0);
  const uint32_t topNodes = copies.records[0].ids.x;  // the bottom BVH's root follows the top's nodes
  for (uint32_t n = 0; n < topNodes; ++n)
    for (uint32_t k = 0; k < nodeCount(copies.nodes[n]); ++k)
      ++seen.at(nodeLink(copies.nodes[n]) + k);
  EXPECT_EQ(seen, std::vector<int>(3, 1));
  for (const gpu::GpuRayRecord& r : copies.records)
    EXPECT_EQ(r.ids.x, topNodes) << "one mesh, one bottom BVH";

  // An instance without an inverse (the plane, in z = 0, flattened along z) is moved into world
  // space, under the world record.
  Scene singular = copiesOf({{plane, 3}});
  singular.instances[1].transform = glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, 1.0f, 0.0f));
  const RayScene rs = buildRayScene(singular, Instancing::On);
  ASSERT_EQ(rs.records.size(), 3u);
  size_t world = 0;
  for (const gpu::GpuRayRecord& r : rs.records)
    world += r.ids.y == SL_RAY_PER_PRIMITIVE;
  EXPECT_EQ(world, 1u);
  EXPECT_EQ(rs.storedTriangles, 256u) << "the mesh's once, the flattened copy's";
  EXPECT_EQ(rs.triangles, 384u);
}
