// Closed convex rooms: opaque planar regions (PatchMesh::region_rings) that
// together are the whole boundary of a convex polytope, every edge of their
// rings shared with exactly one other region's ring. A closed opaque surface
// separates its inside from its outside (Jordan-Brouwer), so nothing inside
// such a room sees anything beyond its box, nor anything outside it in: the
// certain occlusion that no single wall gives (occluder.h needs one planar
// region to block a whole shaft, and a shaft from a room to the room
// diagonally beyond it, or one along its floor, leaves through two walls or
// along the edge between wall and floor). How lighting programs model rooms
// (a closed box each), and how radsim's building benchmark builds them.
//
// Only exact closure counts: an edge met by one ring (an opening, a T-junction
// between rings) or by three leaves its regions out, and clear glazing is no
// part of a room. What is left out is merely not culled.
#pragma once
#include <vector>

#include "core/box_tree.h"
#include "core/patches.h"

namespace radsim {

class ClosedRooms {
  public:
    ClosedRooms() = default;
    // `eps`: the scene's length tolerance (SceneGeometry::epsilon()).
    ClosedRooms(const PatchMesh& mesh, double eps);

    size_t size() const { return boxes_.size(); }
    // The innermost closed room that patch p lies in and faces into (its
    // vertices inside or on the room, a point just in front of it strictly
    // inside), or -1.
    int room_of(size_t patch) const { return patch < room_of_.size() ? room_of_[patch] : -1; }
    // The room's bounding box, grown by the tolerance: what lies in no part
    // of it is outside the room.
    const Box3& box(int room) const { return boxes_[size_t(room)]; }

  private:
    std::vector<Box3> boxes_;
    std::vector<int> room_of_;
};

}  // namespace radsim
