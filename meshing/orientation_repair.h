// Repairing inside-out and back-facing geometry before meshing (issue 16,
// `--fix-orientation`). Exports carry surfaces wound the wrong way; the check
// of solvers/radiosity/orientation.h finds them after a solve, this repairs
// the input polygons so that every one-sided surface shows its front to the
// light:
//   1. Consistency (CGAL Polygon Mesh Processing, orient_polygon_soup;
//      Guéziec et al. 2001): the polygons that share edges are made to agree,
//      so each connected component has one winding, up to a global flip.
//   2. Closed components (no border edge) bound a volume: they end with
//      outward normals (a slab, a wall, a cube), as orient_to_bound_a_volume
//      would, except one that encloses a luminaire, which is a room modelled as
//      a closed inward box and ends facing in. Decided by the signed volume and
//      the generalised winding number at the luminaires (exact, no sampling).
//   3. Open components face the light: sample points on each and direct light
//      from the luminaires with shadow rays (the scene's own ray tracer). A
//      component whose direct light lands mostly on its back is flipped; one
//      no luminaire lights (a ceiling over downlights) faces the side from
//      which it sees the luminaires (their emitting side or not).
//   4. Luminaires last, against the repaired receivers: an emitting component
//      whose light mostly lands on backs is flipped when its other side would
//      put more of its light on fronts (a panel drawn on its housing's bottom
//      but facing into the housing).
// Two-sided materials are never reversed (their patches have twins, the
// winding changes nothing); a component with nothing to decide it keeps the
// winding of most of its area. docs/design.md, "Orientation", says why this
// and not a first solve.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/scene.h"

namespace radsim {

enum class RepairReason {
    Consistency,  // disagreed with its neighbours; nothing else decided the component
    ClosedSolid,  // a closed component made outward
    ClosedRoom,   // a closed component around a luminaire made inward
    FacesLight,   // an open component turned towards the light
    Luminaire,    // an emitter whose light went into backs
};
const char* repair_reason_name(RepairReason r);  // "closed_solid", ...

// Reversed polygons of one material for one reason. `regions` counts their
// planes (coplanar, same facing: the mesher's planar regions).
struct RepairedGroup {
    int material = -1;
    RepairReason reason = RepairReason::Consistency;
    size_t polygons = 0;
    int regions = 0;
    double area_m2 = 0;
};

struct OrientationRepair {
    size_t components = 0, closed_components = 0, reversed_polygons = 0;
    double reversed_area_m2 = 0;
    std::vector<RepairedGroup> groups;  // largest area first
    size_t rays = 0;
    double seconds = 0;
};

// Reverses the polygons of `scene` that face away from the light (above).
// The seed names the random streams of the light sampling.
OrientationRepair repair_orientation(Scene& scene, uint64_t seed);

// Step 1 (orientation_components_cgal.cpp): polygons that share edges made
// consistent. Polygons are joined where they share an edge (vertices equal to
// the bit) that no third polygon shares; `reversed[p]` says whether CGAL
// reversed polygon p to agree with its component, `component[p]` is its
// component, `closed[c]` whether component c has no border edge.
struct SoupComponents {
    std::vector<int> component;
    std::vector<uint8_t> reversed;
    std::vector<uint8_t> closed;
    size_t count() const { return closed.size(); }
};
SoupComponents consistent_components(const std::vector<InputPolygon>& polygons);

}  // namespace radsim
