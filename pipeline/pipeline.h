// The solve pipeline shared by `radsim solve`, `radsim render` and the
// benchmarks: load -> mesh -> form factors -> solve -> sensors.
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/scene.h"
#include "meshing/adaptive_refine.h"
#include "meshing/mesher.h"
#include "meshing/orientation_repair.h"
#include "pipeline/error_estimate.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/hierarchical/hierarchical_solver.h"
#include "solvers/radiosity/form_factors.h"
#include "solvers/radiosity/matrix_free.h"
#include "solvers/radiosity/orientation.h"
#include "solvers/radiosity/radiosity_solver.h"
#include "solvers/sensors/sensors.h"

namespace radsim {

struct ReuseCache;  // pipeline/reuse.h

struct RunOptions {
    Settings settings;        // scene settings overridden by the command line
    double memory_limit = 0;  // bytes
    double balance_tolerance = 1e-6;
    bool compute_sensors = true;
    // With settings.error_estimate, the sensors' error estimate
    // (error_estimate.h: a second solve on coarser patches). Off unless asked
    // for: `solve` and the Python module's solve ask.
    bool estimate_error = false;
    bool refine_to_target = true;  // and refine the patches until it meets the tolerance
    bool quiet_mesher = false;     // the mesher says nothing on stderr (a run's twin)
    // The hierarchical mesh's error-estimate twin (error_estimate.h): its
    // tolerance times this, its resolution area times its square.
    double hierarchy_coarsening = 1;
    std::string checkpoint;  // --checkpoint FILE: resume from it when it exists, keep it up to date
    // What an earlier run left that this one may take (the mesh, the form
    // factors), updated with this run's; null: none kept. Used on the uniform
    // mesh without refinement or a checkpoint.
    ReuseCache* reuse = nullptr;
    // Called with the mesh's key once it is known (after --fix-orientation's
    // repair, which changes it) when `reuse` does not hold that mesh: the
    // command line fills `reuse` from reuse.radsim there (reuse_file.h).
    std::function<void(uint64_t mesh_key, ReuseCache& reuse)> load_reuse;
};

// The uniform mesh's patch area. Given (the scene's or the command line's
// max_patch_area), that; else the scene's own length scale decides it, so
// that a Cornell box in millimetres and a campus in kilometres are meshed
// alike: an edge of a twelfth of the mean free path along the light
// (light_free_path in mean_free_path.h: 4V/S in a closed room, 2.4 m in a
// 4 x 4 x 3 m room, however its walls are modelled; by area over the
// surfaces where nothing emits, as under a sky),
// or a thirtieth of the scene's diagonal where no ray meets a surface, and
// no finer than makes about kPatchBudget patches more than the shapes need at
// any size (predicted from the trial mesh the free path is measured on).
struct PatchSize {
    double area = 0;            // m²
    double mean_free_path = 0;  // m; 0 when the area was given or no ray met a surface
    bool from_scene = false;    // not given: derived as above
    bool budget = false;        // the patch budget decided it
};
constexpr double kEdgesPerFreePath = 12;
constexpr double kPatchBudget = 80000;

// The geometry refers to the mesh, so a RunResult stays where it was made.
struct RunResult {
    RunResult() = default;
    RunResult(const RunResult&) = delete;
    RunResult& operator=(const RunResult&) = delete;
    PatchMesh mesh;
    MeshingStats mesh_stats;
    std::vector<RefineStats> refine_stats;  // one per adaptive pass
    PatchSize patch_size;                   // of the uniform mesh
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
    LuminaireShot sky_shot;    // the sky's part of it: its totals (no irradiance)
    std::vector<std::vector<SensorReading>> sensors;
    SensorErrorEstimate error_estimate;  // when RunOptions::estimate_error
    SensorOptions sensor_options;        // what the sensors were computed with
    size_t rays = 0;
    std::vector<std::pair<std::string, double>> timings;  // stage -> seconds, in order
    std::vector<std::string> reused;  // taken from RunOptions::reuse: "mesh", "form_factors"
    // The keys of this run's mesh and form factors (reuse.h) where a later run
    // could take them (RunOptions::reuse was given and applied); 0 otherwise.
    uint64_t mesh_key = 0, ff_key = 0;
    std::vector<std::string>
        mesh_warnings;  // the mesher's warning lines (MeshingOptions::warnings)
};

PatchSize uniform_patch_area(const Scene& scene, const Settings& settings);

void run_pipeline(const Scene& scene, const RunOptions& opt, RunResult& r);

// r takes next's mesh, solution and sensors (a finer run of the same scene:
// error_estimate.h's refinement), its geometry and luminaires built again
// on them; r keeps its mesher's warnings and what it reused, and counts
// next's rays, its stages' times as next's and what came before as
// "error_estimate".
void adopt_run(const Scene& scene, RunResult& r, RunResult& next);

// With settings.fix_orientation: `scene` with its polygons reversed where they
// face away from the light (meshing/orientation_repair.h), the repair noted in
// r (repair, repaired, its time and rays). Without: `scene` as it is.
Scene repaired_scene(const Scene& scene, const Settings& settings, RunResult& r);

}  // namespace radsim
