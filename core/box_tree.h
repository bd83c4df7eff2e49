// A bounding-volume hierarchy over axis-aligned boxes, for the queries that
// are not rays (shaft culling: "does anything enter this volume?"). Built by
// Embree's generic builder (rtcBuildBVH, SAH, binary) and flattened into one
// array of nodes traversed here, depth first, with caller-supplied tests.
#pragma once
#include <cstdint>
#include <vector>

#include "core/vec.h"

namespace radsim {

struct Box3 {
    Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    void extend(const Vec3& p) {
        lo = vmin(lo, p);
        hi = vmax(hi, p);
    }
    void extend(const Box3& b) {
        lo = vmin(lo, b.lo);
        hi = vmax(hi, b.hi);
    }
    bool empty() const { return !(lo.x <= hi.x); }
    bool overlaps(const Box3& b) const {
        return lo.x <= b.hi.x && b.lo.x <= hi.x && lo.y <= b.hi.y && b.lo.y <= hi.y &&
               lo.z <= b.hi.z && b.lo.z <= hi.z;
    }
};

class BoxTree {
  public:
    BoxTree() = default;
    // Primitive k has box boxes[k]; queries report k.
    explicit BoxTree(const std::vector<Box3>& boxes);

    // Depth-first search: descends into nodes whose box passes `box_test(box)`
    // and calls `prim_test(k)` for the primitives of the leaves reached; stops
    // and returns true at the first primitive for which it returns true.
    template <class BoxTest, class PrimTest>
    bool any(BoxTest&& box_test, PrimTest&& prim_test) const;

    size_t node_count() const { return nodes_.size(); }

  private:
    struct Node {
        Box3 box;
        uint32_t index =
            0;  // inner: the second child (the first follows this node); leaf: first of prims_
        uint32_t count = 0;  // 0 for an inner node, else the number of primitives
    };
    std::vector<Node> nodes_;
    std::vector<uint32_t> prims_;
};

template <class BoxTest, class PrimTest>
bool BoxTree::any(BoxTest&& box_test, PrimTest&& prim_test) const {
    if (nodes_.empty()) return false;
    uint32_t stack[96];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const Node& nd = nodes_[stack[--top]];
        if (!box_test(nd.box)) continue;
        if (nd.count > 0) {
            for (uint32_t k = nd.index; k < nd.index + nd.count; ++k)
                if (prim_test(int(prims_[k]))) return true;
            continue;
        }
        const uint32_t self = uint32_t(&nd - nodes_.data());
        stack[top++] = nd.index;
        stack[top++] = self + 1;
    }
    return false;
}

}  // namespace radsim
