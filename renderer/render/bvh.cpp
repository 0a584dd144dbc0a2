#include "render/bvh.h"

#include <algorithm>
#include <array>
#include <memory>

#include <tbb/parallel_invoke.h>

namespace shadelab {

float Aabb::area() const
{
  if (empty()) return 0.0f;
  const glm::vec3 d = hi - lo;
  return d.x * d.y + d.y * d.z + d.z * d.x;
}

namespace {

constexpr int kBins = 16;
constexpr uint32_t kLeafSize = 4;
// Past this depth a node splits at the median, which halves it, so no leaf ends deeper than the
// traversal stack (SL_RAY_STACK_SIZE) reaches.
constexpr uint32_t kMedianDepth = SL_RAY_STACK_SIZE - 24;
// Subtrees of more primitives than this are built as parallel tasks.
constexpr uint32_t kParallelSize = 8192;

struct Node {
  Aabb box;
  uint32_t first = 0, count = 0;  // leaf: the range of `refs`
  uint32_t axis = 0;
  std::unique_ptr<Node> left, right;
  uint32_t nodes = 1, depth = 1;  // in this subtree
};

struct Builder {
  std::span<const Aabb> boxes;
  std::vector<glm::vec3> centroids;
  std::vector<uint32_t> refs;

  std::unique_ptr<Node> build(uint32_t first, uint32_t count, uint32_t depth)
  {
    auto node = std::make_unique<Node>();
    Aabb centroidBox;
    for (uint32_t i = first; i < first + count; ++i) {
      node->box.grow(boxes[refs[i]]);
      centroidBox.grow(centroids[refs[i]]);
    }
    node->first = first;
    node->count = count;
    if (count <= 1 || depth >= SL_RAY_STACK_SIZE - 1) return node;
    const glm::vec3 extent = centroidBox.hi - centroidBox.lo;
    const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
    uint32_t mid = first;
    if (extent[axis] <= 0.0f || depth >= kMedianDepth) {
      // Coincident centroids (or too deep for the SAH): split the range in half.
      if (count <= kLeafSize && depth < kMedianDepth) return node;
      mid = first + count / 2;
      std::nth_element(refs.begin() + first, refs.begin() + mid, refs.begin() + first + count,
                       [&](uint32_t a, uint32_t b) { return centroids[a][axis] < centroids[b][axis]; });
    } else {
      std::array<Aabb, kBins> bins;
      std::array<uint32_t, kBins> counts{};
      const float scale = float(kBins) / extent[axis];
      auto binOf = [&](uint32_t ref) { return std::min(int((centroids[ref][axis] - centroidBox.lo[axis]) * scale), kBins - 1); };
      for (uint32_t i = first; i < first + count; ++i) {
        const int b = binOf(refs[i]);
        bins[size_t(b)].grow(boxes[refs[i]]);
        ++counts[size_t(b)];
      }
      // Sweep from the right, then from the left: cost of splitting after bin b.
      std::array<float, kBins - 1> rightCost{};
      Aabb acc;
      uint32_t n = 0;
      for (int b = kBins - 1; b > 0; --b) {
        acc.grow(bins[size_t(b)]);
        n += counts[size_t(b)];
        rightCost[size_t(b - 1)] = acc.area() * float(n);
      }
      acc = Aabb{};
      n = 0;
      float best = 3.0e38f;
      int split = -1;
      for (int b = 0; b < kBins - 1; ++b) {
        acc.grow(bins[size_t(b)]);
        n += counts[size_t(b)];
        const float cost = acc.area() * float(n) + rightCost[size_t(b)];
        if (n > 0 && n < count && cost < best) {
          best = cost;
          split = b;
        }
      }
      // A leaf costs its primitives; a split one traversal step (taken as one primitive test) more.
      const float leafCost = node->box.area() * float(count);
      if (split < 0 || (count <= kLeafSize && best + node->box.area() >= leafCost)) {
        if (count <= kLeafSize) return node;
        mid = first + count / 2;
        std::nth_element(refs.begin() + first, refs.begin() + mid, refs.begin() + first + count,
                         [&](uint32_t a, uint32_t b) { return centroids[a][axis] < centroids[b][axis]; });
      } else {
        mid = uint32_t(
          std::partition(refs.begin() + first, refs.begin() + first + count, [&](uint32_t r) { return binOf(r) <= split; }) -
          refs.begin());
      }
    }
    node->axis = uint32_t(axis);
    auto buildLeft = [&] { node->left = build(first, mid - first, depth + 1); };
    auto buildRight = [&] { node->right = build(mid, first + count - mid, depth + 1); };
    if (count > kParallelSize)
      tbb::parallel_invoke(buildLeft, buildRight);
    else {
      buildLeft();
      buildRight();
    }
    node->nodes = 1 + node->left->nodes + node->right->nodes;
    node->depth = 1 + std::max(node->left->depth, node->right->depth);
    return node;
  }
};

void flatten(const Node& n, HostVector<gpu::GpuBvhNode>& out)
{
  const size_t self = out.size();
  if (!n.left) {
    out.push_back(bvhNode(n.box.lo, n.box.hi, n.first, n.count, n.axis));
    return;
  }
  out.push_back({});
  flatten(*n.left, out);
  out[self] = bvhNode(n.box.lo, n.box.hi, uint32_t(out.size()), 0, n.axis);
  flatten(*n.right, out);
}

}  // namespace

Bvh buildBvh(std::span<const Aabb> boxes)
{
  Bvh bvh;
  if (boxes.empty()) {
    bvh.nodes.push_back(bvhNode(glm::vec3(3.0e38f), glm::vec3(-3.0e38f), 0, 0, 0));
    bvh.depth = 1;
    return bvh;
  }
  Builder b{boxes, std::vector<glm::vec3>(boxes.size()), std::vector<uint32_t>(boxes.size())};
  for (size_t i = 0; i < boxes.size(); ++i) {
    b.centroids[i] = (boxes[i].lo + boxes[i].hi) * 0.5f;
    b.refs[i] = uint32_t(i);
  }
  const std::unique_ptr<Node> root = b.build(0, uint32_t(boxes.size()), 1);
  bvh.nodes.reserve(root->nodes);
  flatten(*root, bvh.nodes);
  bvh.order = std::move(b.refs);
  bvh.depth = root->depth;
  return bvh;
}

}  // namespace shadelab
