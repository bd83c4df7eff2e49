#include "core/box_tree.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <stdexcept>

#include "core/embree_device.h"

namespace radsim {

namespace {

// The builder's own node types, allocated by Embree and flattened afterwards.
struct BuildNode {
    bool leaf;
};
struct InnerNode : BuildNode {
    RTCBounds bounds[2];
    BuildNode* child[2];
};
struct LeafNode : BuildNode {
    uint32_t count;
    uint32_t ids[1];  // `count` of them
};

void* create_node(RTCThreadLocalAllocator alloc, unsigned children, void*) {
    if (children != 2)
        throw std::logic_error("box tree: the builder asked for a node of arity other than 2");
    auto* n = static_cast<InnerNode*>(rtcThreadLocalAlloc(alloc, sizeof(InnerNode), 16));
    n->leaf = false;
    return n;
}
void set_children(void* node, void** child, unsigned count, void*) {
    for (unsigned k = 0; k < count; ++k)
        static_cast<InnerNode*>(node)->child[k] = static_cast<BuildNode*>(child[k]);
}
void set_bounds(void* node, const RTCBounds** b, unsigned count, void*) {
    for (unsigned k = 0; k < count; ++k) static_cast<InnerNode*>(node)->bounds[k] = *b[k];
}
void* create_leaf(RTCThreadLocalAllocator alloc, const RTCBuildPrimitive* prims, size_t count,
                  void*) {
    auto* n = static_cast<LeafNode*>(rtcThreadLocalAlloc(alloc, sizeof(LeafNode) + 4 * count, 16));
    n->leaf = true;
    n->count = uint32_t(count);
    for (size_t k = 0; k < count; ++k) n->ids[k] = prims[k].primID;
    return n;
}

// Float boxes that contain the double ones: round each bound outwards.
float down(double x) {
    float f = float(x);
    return double(f) > x ? std::nextafter(f, -INFINITY) : f;
}
float up(double x) {
    float f = float(x);
    return double(f) < x ? std::nextafter(f, INFINITY) : f;
}

Box3 to_box(const RTCBounds& b) {
    Box3 r;
    r.lo = Vec3(b.lower_x, b.lower_y, b.lower_z);
    r.hi = Vec3(b.upper_x, b.upper_y, b.upper_z);
    return r;
}

}  // namespace

BoxTree::BoxTree(const std::vector<Box3>& boxes) {
    std::vector<RTCBuildPrimitive> prims;
    prims.reserve(boxes.size());
    for (size_t k = 0; k < boxes.size(); ++k) {
        const Box3& b = boxes[k];
        if (b.empty()) continue;
        RTCBuildPrimitive p;
        p.lower_x = down(b.lo.x);
        p.lower_y = down(b.lo.y);
        p.lower_z = down(b.lo.z);
        p.upper_x = up(b.hi.x);
        p.upper_y = up(b.hi.y);
        p.upper_z = up(b.hi.z);
        p.geomID = 0;
        p.primID = unsigned(k);
        prims.push_back(p);
    }
    if (prims.empty()) return;
    RTCBVH bvh = rtcNewBVH(embree_device());
    RTCBuildArguments args = rtcDefaultBuildArguments();
    args.buildQuality = RTC_BUILD_QUALITY_MEDIUM;
    args.maxBranchingFactor = 2;
    args.maxLeafSize = 8;
    args.bvh = bvh;
    args.primitives = prims.data();
    args.primitiveCount = prims.size();
    args.primitiveArrayCapacity = prims.size();
    args.createNode = create_node;
    args.setNodeChildren = set_children;
    args.setNodeBounds = set_bounds;
    args.createLeaf = create_leaf;
    auto* root = static_cast<BuildNode*>(rtcBuildBVH(&args));
    if (!root) {
        rtcReleaseBVH(bvh);
        throw std::runtime_error("Embree could not build the box tree");
    }
    // Flatten depth first: an inner node's first child follows it, its second is at `index`.
    struct Todo {
        const BuildNode* node;
        Box3 box;
        int64_t parent;  // node whose `index` points here (second children), or -1
    };
    // The root's box: the union of the (outward-rounded) primitive boxes.
    std::vector<Todo> todo{{root, Box3{}, -1}};
    for (const RTCBuildPrimitive& p : prims) {
        todo[0].box.extend(Vec3(p.lower_x, p.lower_y, p.lower_z));
        todo[0].box.extend(Vec3(p.upper_x, p.upper_y, p.upper_z));
    }
    while (!todo.empty()) {
        Todo t = todo.back();
        todo.pop_back();
        if (t.parent >= 0) nodes_[size_t(t.parent)].index = uint32_t(nodes_.size());
        Node nd;
        nd.box = t.box;
        if (t.node->leaf) {
            const auto* l = static_cast<const LeafNode*>(t.node);
            nd.index = uint32_t(prims_.size());
            nd.count = l->count;
            for (uint32_t k = 0; k < l->count; ++k) prims_.push_back(l->ids[k]);
            nodes_.push_back(nd);
            continue;
        }
        const auto* in = static_cast<const InnerNode*>(t.node);
        nodes_.push_back(nd);
        // Second child first on the stack, so the first child is flattened right after this node.
        todo.push_back({in->child[1], to_box(in->bounds[1]), int64_t(nodes_.size() - 1)});
        todo.push_back({in->child[0], to_box(in->bounds[0]), -1});
    }
    rtcReleaseBVH(bvh);
}

}  // namespace radsim
