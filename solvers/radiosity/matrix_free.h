// Progressive radiosity without a stored matrix (Cohen, Chen, Wallace &
// Greenberg 1988): when the form-factor matrix would not fit in memory, each
// shot computes its row on demand by casting hemisphere rays from the shooting
// patch. Direct light comes first from the accurate kernel (direct_light.h),
// then unshot power is shot in Southwell order (halving-threshold sweeps).
// With glazing the emitters' direct light is shot by rays too; rays cross
// clear panes by Russian roulette on their transmittance, and diffusing
// panes send tau H on from their other face.
// Power is accounted ray by ray, so absorbed + escaped + unshot = emitted exactly.
#pragma once
#include "solvers/geometry/scene_geometry.h"
#include "solvers/lights/point_lights.h"
#include "solvers/radiosity/radiosity_solver.h"

namespace radsim {

struct MatrixFreeOptions {
    int rays_per_shot = 1024;
    uint64_t seed = 1;
    double tolerance = 1e-4;  // on the unshot power, relative to the emitted power
    double balance_tolerance = 1e-6;
    int max_sweeps = 10000;
    int emitter_points = 16;
    int visibility_rays = 4;
    // The luminaires' and the sky's first shot (point_lights.h, sky_light.h),
    // or null: their direct light joins the patches' in step 1, and their
    // flux the balance.
    const LuminaireShot* shot = nullptr;
};

struct MatrixFreeResult {
    RadiositySolution solution;  // residual = unshot power / emitted power
    EnergyBalance energy;
    size_t rays = 0;
    size_t shots = 0;
};

MatrixFreeResult solve_matrix_free(const SceneGeometry& geo, const MatrixFreeOptions& opt);

}  // namespace radsim
