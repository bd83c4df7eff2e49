// The solve pipeline shared by `radsim solve`, `radsim render` and the
// benchmarks: load -> mesh -> form factors -> solve -> sensors.
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/scene.h"
#include "meshing/adaptive_refine.h"
#include "meshing/mesher.h"
#include "meshing/orientation_repair.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/hierarchical/hierarchical_solver.h"
#include "solvers/radiosity/form_factors.h"
#include "solvers/radiosity/matrix_free.h"
#include "solvers/radiosity/orientation.h"
#include "solvers/radiosity/radiosity_solver.h"
#include "solvers/sensors/sensors.h"

namespace radsim {

struct RunOptions {
    Settings settings;        // scene settings overridden by the command line
    double memory_limit = 0;  // bytes
    double balance_tolerance = 1e-6;
    bool compute_sensors = true;
    std::string checkpoint;  // --checkpoint FILE: resume from it when it exists, keep it up to date
};

// The geometry refers to the mesh, so a RunResult stays where it was made.
struct RunResult {
    RunResult() = default;
    RunResult(const RunResult&) = delete;
    RunResult& operator=(const RunResult&) = delete;
    PatchMesh mesh;
    MeshingStats mesh_stats;
    std::vector<RefineStats> refine_stats;  // one per adaptive pass
    bool matrix_free = false;               // solved without storing the form factors
    bool hierarchical = false;              // mesh: the leaves of the hierarchy
    HierarchicalStats hierarchy;
    std::unique_ptr<SceneGeometry> geometry;
    FormFactors ff;
    RadiositySolution solution;
    EnergyBalance energy;
    Orientation orientation;  // light on back faces (empty when matrix-free)
    bool repaired = false;    // --fix-orientation ran before meshing
    OrientationRepair repair;
    // The luminaires (core/luminaire.h) as point sources, and their first
    // shot into the patches; null and empty when the scene has none.
    std::unique_ptr<PointLights> point_lights;
    std::unique_ptr<Sky> sky;  // the scene's sky, for the sensors and views
    LuminaireShot luminaires;  // the first shot of the luminaires and the sky
    std::vector<std::vector<SensorReading>> sensors;
    SensorOptions sensor_options;  // what the sensors were computed with
    size_t rays = 0;
    std::vector<std::pair<std::string, double>> timings;  // stage -> seconds, in order
};

void run_pipeline(const Scene& scene, const RunOptions& opt, RunResult& r);

// With settings.fix_orientation: `scene` with its polygons reversed where they
// face away from the light (meshing/orientation_repair.h), the repair noted in
// r (repair, repaired, its time and rays). Without: `scene` as it is.
Scene repaired_scene(const Scene& scene, const Settings& settings, RunResult& r);

}  // namespace radsim
