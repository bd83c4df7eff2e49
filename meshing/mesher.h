// Scene -> patch mesh. Input polygons are grouped into planar regions
// (coplanar, same material, same facing), each region is the union of its
// polygons (which repairs overlaps, slivers, T-junctions and duplicate
// vertices of real exports) less what later coincident surfaces of other
// materials cover, and the result is remeshed into well-shaped
// triangles of at most max_patch_area by constrained Delaunay refinement,
// with patch edges along the lines where other surfaces stand on the region,
// pass through it or hang close in front of it.
#pragma once
#include <string>
#include <vector>

#include "core/patches.h"
#include "core/scene.h"

namespace radsim {

struct MeshingOptions {
    double max_patch_area = 0.05;    // m²
    double min_angle_bound = 0.125;  // CGAL's B = sin²(min angle): 0.125 -> 20.7°
    bool warn = true;  // a line on stderr per region CGAL failed on (off for trial meshes)
    // Where the warning lines (as printed) are also kept, or null: a run that
    // reuses the mesh says them again (pipeline/reuse.h).
    std::vector<std::string>* warnings = nullptr;
};

struct MeshingStats {
    size_t input_polygons = 0, regions = 0, patches = 0, vertices = 0;
    size_t size_only_regions = 0;  // regions whose small input angles ruled out the angle bound
    size_t fallback_regions = 0;   // regions meshed without refinement (CGAL could not)
    size_t recovered_regions =
        0;  // regions on which CGAL failed, meshed another way (a warning each on stderr)
    size_t dropped_polygons = 0;  // degenerate after snapping to the region's plane
    size_t contact_edges = 0;     // where another surface stands on, passes through or hangs close
                                  // before a region: patch edges
    double input_area = 0;        // sum of the input polygons
    double region_area = 0;       // area of the unions (overlaps counted once), less covered_area,
                                  // as triangulated (after the boundary's simplification)
    double covered_area = 0;      // given up where two surfaces coincide (the later one is kept)
    double dropped_area = 0;      // of input polygons left out: slivers thinner than the
                                  // simplification, and where CGAL failed
    double mesh_area = 0;         // sum of the patch areas (front side)
    double min_angle_deg = 180, max_aspect = 0;
    double well_shaped_area = 0;  // area of patches whose smallest angle is at least 20°
};

PatchMesh mesh_scene(const Scene& scene, const MeshingOptions& opt, MeshingStats* stats = nullptr);

}  // namespace radsim
