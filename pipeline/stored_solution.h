// A solve's answer kept in its output directory (DIR/solution.radsim) for a
// later `radsim render` of the same scene and settings, which then renders
// from it instead of solving again (interface.md, "Additions", Reuse): the
// patch mesh and its radiosity, under the key of everything they depend on.
#pragma once
#include <cstdint>
#include <string>

#include "pipeline/pipeline.h"

namespace radsim {

constexpr const char* kStoredSolutionFile = "solution.radsim";

// Everything a solve's mesh and radiosity depend on, computed from the scene
// before meshing: the mesh's inputs (mesh_key), each material's light
// (reflectance, emission, transmittance), the luminaires, the sky, and the
// settings that change the answer (solver, tolerance, iterations, seed,
// rays, refinement, mesh method, matrix-free). Not the threads or the
// sensors: they change neither.
uint64_t solution_key(const Scene& scene, const Settings& settings);

// The file's bytes for r (written with the solve's other outputs).
std::string stored_solution_data(uint64_t key, const RunResult& r);

// Fills r.mesh, r.geometry, r.solution (radiosity, irradiance),
// r.ff.rays_per_patch, r.matrix_free and r.hierarchical from the file at
// `path` when it holds `key`. False when there is no such file, it holds
// another key, or it is not a whole solution file (then nothing is changed
// and the caller solves).
bool read_stored_solution(const std::string& path, uint64_t key, RunResult& r);

}  // namespace radsim
