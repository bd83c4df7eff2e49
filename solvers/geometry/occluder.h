// A planar region as an opaque occluder: does it certainly block every
// segment between two boxes? The converse of shaft culling (shaft.h): a lamp
// behind a wall then needs no shadow ray at all.
//
// The segments between two convex sets A and B on opposite sides of a plane
// cross it inside the convex hull H of the crossings of the segments between
// their vertices (a central projection from a point onto a plane maps convex
// sets to convex sets; apply it from every vertex of A, then of B). For two
// boxes that is the hull of 64 points. The region blocks them all when H lies
// inside it with a margin: no boundary edge of the region comes within the
// margin of H (separating axis test, exact for a segment against a convex
// polygon) and one point of H is inside (crossing number over all rings).
#pragma once
#include <vector>

#include "core/box_tree.h"
#include "core/vec.h"

namespace radsim {

class PlanarOccluder {
  public:
    PlanarOccluder() = default;
    // `rings`: the region's boundary (outer rings and holes, any orientation), all in one plane.
    explicit PlanarOccluder(const std::vector<std::vector<Vec3>>& rings);

    bool empty() const { return rings_.empty(); }
    // True only when every segment from a point of a to a point of b crosses
    // the region at least `margin` inside its boundary, with a and b strictly
    // (beyond `margin`) on opposite sides of its plane.
    bool blocks(const Box3& a, const Box3& b, double margin) const;

  private:
    Vec3 n_, t_, b_, o_;  // plane normal, in-plane axes, origin
    double d_ = 0;        // n · x = d on the plane
    std::vector<std::vector<Vec2>> rings_;
    Vec2 lo_{0, 0}, hi_{0, 0};  // the rings' 2D bounding box
};

}  // namespace radsim
