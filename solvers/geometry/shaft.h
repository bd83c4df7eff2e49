// Shaft culling (Haines & Wallace, "Shaft Culling for Efficient Ray-Cast
// Radiosity", 2nd Eurographics Workshop on Rendering, 1991). The shaft of two
// axis-aligned boxes A and B is the box around both cut by the planes through
// an edge of A and the parallel edge of B wherever one box sticks out on one
// side and the other on the adjacent side; it contains the convex hull of A
// and B, hence every segment from a point of A to a point of B. When no
// surface enters it, no shadow ray between the two can be blocked.
//
// The tests are conservative: an object is outside only when all of it lies
// beyond one plane (within `tol`); what straddles several planes counts as
// inside and costs rays, never a wrong answer.
#pragma once
#include "core/box_tree.h"
#include "core/vec.h"

namespace radsim {

class Shaft {
  public:
    Shaft(const Box3& a, const Box3& b);

    // False when box b certainly lies outside the shaft.
    bool may_overlap(const Box3& b, double tol) const;
    // False when the triangle certainly lies outside the shaft (beyond one face, or
    // within `tol` inside it: a surface touching the shaft's boundary does not enter).
    bool may_enter(const Vec3& p0, const Vec3& p1, const Vec3& p2, double tol) const;
    int plane_count() const { return count_; }

  private:
    Box3 box_;
    int count_ = 0;
    Vec3 n_[12];      // outward unit normals of the connecting planes ...
    double d_[12]{};  // ... outside where dot(n, x) > d
};

}  // namespace radsim
