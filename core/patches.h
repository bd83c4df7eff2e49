// The patch mesh as flat arrays: what meshing hands to the solvers, the ray
// tracer and the writers (STYLE.md, "Flat data for the hot loops").
#pragma once
#include <cstdint>
#include <vector>

#include "core/vec.h"

namespace radsim {

// Each geometric triangle is one patch seen from its front. A two-sided
// material adds a twin patch for the back (same triangle, flipped normal).
struct PatchMesh {
    // Per vertex. Vertices are shared only within one planar region, so that
    // interpolation never averages across a crease or a material change.
    std::vector<Vec3> positions;
    std::vector<uint32_t> vertex_patch_offsets;  // CSR: patches around vertex v are
    std::vector<uint32_t> vertex_patches;        // vertex_patches[offsets[v] .. offsets[v+1])

    // Per patch.
    std::vector<uint32_t> tri;  // 3 vertex ids per patch (a twin has its own reversed copies)
    std::vector<Vec3> centroid, normal;
    std::vector<double> area;
    std::vector<Rgb> reflectance, exitance;  // exitance: emitted W/m²
    // Clear glazing's normal transmittance (core/glazing.h), per patch; empty
    // when nothing transmits (then every patch is opaque).
    std::vector<Rgb> transmittance;
    // Diffusing glazing's diffuse transmittance (Material::diffuse_transmittance),
    // per patch, the same on a pane's front and its twin; empty when no material
    // diffuses. Rays stop at such a pane: its light crosses as radiosity,
    // B_i = E_i + rho_i H_i + tau_i H_twin(i).
    std::vector<Rgb> diffuse_transmittance;
    std::vector<int> material;
    std::vector<int> region;       // planar region id (coplanar, same material)
    std::vector<int> twin;         // back-side patch of a two-sided triangle, or -1
    std::vector<uint8_t> is_twin;  // 1 for the back-side copy (not in the ray-tracing geometry)

    // The ray-tracing geometry: triangle k of the accelerator is patch geom_patch[k].
    std::vector<uint32_t> geom_patch;

    // Per planar region (index: region id): the boundary rings its patches
    // exactly fill (outer rings counter-clockwise about the region's normal,
    // holes clockwise); empty where unknown (also for meshes built by hand).
    // An opaque occluder for the shaft tests.
    std::vector<std::vector<std::vector<Vec3>>> region_rings;

    size_t size() const { return area.size(); }
    bool glazed() const { return !transmittance.empty(); }
    bool clear(size_t patch) const { return glazed() && !transmittance[patch].is_zero(); }
    bool diffusing() const { return !diffuse_transmittance.empty(); }
    bool diffuses(size_t patch) const {
        return diffusing() && !diffuse_transmittance[patch].is_zero();
    }
    Vec3 vertex(uint32_t patch, int k) const { return positions[tri[3 * patch + k]]; }
    double total_area() const;
    // Patch that a ray hitting geometry triangle k reaches, given which side it hit; -1 for the
    // back of a one-sided patch (which absorbs all).
    int hit_patch(uint32_t k, bool front) const {
        uint32_t p = geom_patch[k];
        return front ? int(p) : twin[p];
    }
    void build_vertex_adjacency();  // fills vertex_patch_offsets / vertex_patches from tri
};

}  // namespace radsim
