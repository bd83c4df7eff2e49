// The 2D work of meshing one planar region with CGAL, behind plain types so
// that CGAL's headers stay in region_mesher_cgal.cpp.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "core/vec.h"

namespace radsim {

using Ring2 = std::vector<Vec2>;  // a closed polygon, no repeated last point

struct RegionTriangles {
    std::vector<Vec2> points;
    std::vector<int> tri;  // 3 per triangle, counter-clockwise
    double union_area = 0;
    bool angle_bounded = true;  // false: small input angles forced a size-only refinement
    bool refined = true;        // false: refinement failed and the plain CDT was kept
    // The rings the triangles fill (outer boundaries counter-clockwise, holes
    // clockwise; after simplification, as triangulated): an opaque occluder
    // for the "certainly blocked" shaft test.
    std::vector<Ring2> boundary;
    size_t contact_edges = 0;  // contact stretches that became edges
    double covered_area = 0;   // of the union, given up to coincident surfaces (`covered`)
    // Where CGAL failed (threw CGAL::Failure_exception, or its input was found
    // unsafe) and the region was meshed another way: what and how.
    std::string failure;
    double dropped_area =
        0;  // of the input polygons, left out (slivers thinner than simplify_tol, CGAL failures)
};

// Union of simple counter-clockwise polygons (coordinates already snapped),
// triangulated into triangles of area <= max_area, angles bounded by
// `angle_bound` (CGAL's B = sin² of the smallest angle) wherever a triangle is
// larger than max_area/16. Polygons that are not simple are triangulated by
// a fan first. Never throws for geometric reasons: where CGAL fails, the
// region is meshed another way and `failure` says how (std::bad_alloc and
// everything not CGAL's own passes through).
// `simplify_tol` drops boundary vertices that deviate less than it from the
// chord of their neighbours, unless the rings would then cross, and rings
// thinner than it (outer ones count in dropped_area).
// `contacts`: segments along which other surfaces touch the region (the foot
// of a block standing on a floor), pass through it (a wall through a slab) or
// hang close in front of it (a lamp under a ceiling). Their stretches inside
// the domain, running on to its boundary where they reach it, become edges of
// the triangulation, inserted after its refinement, so that no patch
// straddles the lit floor and the part hidden under the block (a straddling
// patch averages the two, every sensor that sees it is off, and the light it
// sends out from its buried part is lost). Stretches far below a patch, or
// that would meet others at slivers of angles, are left out.
// `covered`: polygons of other surfaces that lie in the region's plane and
// face the same way (a slab's edge flush with a wall's face, a window frame
// flush with its wall). Only one surface can be there: the union of `covered`
// is cut out of the region, so that the light reaching that spot is counted
// once (two coincident patches would each receive it in full, and reciprocity
// between them and the rest of the scene fails).
RegionTriangles mesh_region(const std::vector<Ring2>& polygons, double max_area, double angle_bound,
                            double simplify_tol,
                            const std::vector<std::array<Vec2, 2>>& contacts = {},
                            const std::vector<Ring2>& covered = {});

}  // namespace radsim
