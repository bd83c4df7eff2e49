// What a later solve of a changed scene can take from an earlier one
// (interface.md, "Additions", Reuse; the seed's form-factor caching): the
// mesh, while the geometry and what the mesher reads of the materials are
// unchanged; the form factors, while moreover the rays, the seed and which
// patches emit, reflect and are lit are unchanged. The matrix reads nothing
// else of the light (form_factors.cpp, classify_rows: only whether a patch
// emits and whether it reflects), so new reflectances, emitter outputs and
// luminaire dimming re-solve on it, and the answer is the one a fresh run
// with the same seed gives, byte for byte.
#pragma once
#include <cstdint>

#include "pipeline/pipeline.h"

namespace radsim {

struct ReuseCache {
    uint64_t mesh_key = 0;  // 0: empty
    PatchMesh mesh;
    MeshingStats mesh_stats;
    std::vector<std::string> mesh_warnings;  // the mesher's lines, said again on reuse
    PatchSize patch_size;
    uint64_t ff_key = 0;  // 0: empty
    FormFactors ff;
    // False: the pipeline only takes from the cache and stores nothing back
    // (the command line writes reuse.radsim from the run's result instead,
    // reuse_file.h, without a second copy of the matrix in memory).
    bool keep = true;
};

// Everything the uniform mesh depends on: the polygons (their vertices bit
// for bit, material and order), each material's sidedness and transmittance,
// and the patch area asked for (or none: the scene decides it). Never 0.
uint64_t mesh_key(const Scene& scene, const Settings& settings);

// Everything the form factors of `mesh` depend on besides the mesh itself
// (mesh_key): the rays, the seed, the options, and per patch whether it
// emits, whether it reflects and whether the luminaires or the sky light it.
// Never 0.
uint64_t form_factor_key(uint64_t mesh_key, const PatchMesh& mesh, const FormFactorOptions& fo);

// The patches' reflectance and exitance from the scene's materials (a mesh
// taken from the cache was made with the earlier ones).
void refresh_materials(const Scene& scene, PatchMesh& mesh);

}  // namespace radsim
