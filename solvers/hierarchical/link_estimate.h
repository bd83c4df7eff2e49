// The transfer of one link of the hierarchy and a bound on its error: what
// the refinement oracle weighs (Hanrahan, Salzman & Aupperle 1991, sec. 4;
// Lischinski, Tampieri & Greenberg 1994 for error bounds over an interval of
// the kernel's values).
//   - A surface source: Lambert's closed-form point-to-polygon factor
//     (point_polygon.h) at four points of the receiver; their mean is the
//     link's unoccluded factor and their spread the kernel's variation.
//   - A cluster source: its projected area towards each receiver point over
//     pi r², times the receiver's cosine (the cluster as a point source of
//     its elements' summed intensity; Sillion 1995), and a spread that grows
//     with the cluster's size over its distance.
//   - Either side in a closed convex room (closed_rooms.h) and the other
//     beyond the room's box: culled exactly, before anything is estimated.
//   - A cluster behind one planar surface (a room's wall, seen from the room
//     next door) is culled exactly: the surface blocks every segment between
//     the receiver's box and the cluster's (occluder.h), so the link is 0 and
//     dropped, rather than split down to surfaces that rays then find hidden.
//   - Visibility: four rays between the quadrature points and points drawn
//     on the other side, on Embree (none in a convex scene). Where they
//     disagree a shadow boundary crosses the pair (discontinuity-aware
//     refinement, seed slide 91), and its uncertainty makes the oracle split
//     the link. A lamp's link whose rays agree is marked too unless shaft
//     culling (shaft.h) proves the pair unoccluded: four rays miss a sliver
//     of the lamp seen past a blocker, and the receiver is then split down
//     to the resolution area rather than have the sliver spread over a
//     shadow (the same test in the receiver's leaves finds the edge).
#pragma once
#include <cstdint>

#include "solvers/geometry/scene_geometry.h"
#include "solvers/hierarchical/hierarchy.h"

namespace radsim {

struct LinkCounters {
    uint64_t rays = 0, links = 0;
    uint64_t shadow_splits = 0;  // kept by the solver: links split while partly visible
    uint64_t culled = 0;         // cluster links that one planar surface certainly blocks
};

// The link by which surface node `recv` gathers from node `src`.
Link estimate_link(const Hierarchy& h, const SceneGeometry& geo, uint32_t recv, uint32_t src,
                   uint64_t seed, LinkCounters& counters);

}  // namespace radsim
