// The solve pipeline (pipeline/pipeline.h): what it refuses rather than
// silently ignores, and the limits it checks before each stage.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "core/error.h"
#include "core/photometry.h"
#include "core/scene_reader.h"
#include "meshing/mesher.h"
#include "pipeline/checkpoint.h"
#include "pipeline/pipeline.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/hierarchical/mean_free_path.h"
#include "solvers/radiosity/form_factors.h"
#include "test_util.h"

namespace radsim {
namespace {

// The bundled Cornell box, coarse and with few rays: these tests are about
// what the pipeline decides, not about the answer.
Scene cornell() {
    Scene s = read_scene_file(test::source_path("data/cornell-box/scene.json"));
    s.settings.max_patch_area = 0.004;
    s.settings.rays_per_patch = 64;
    s.settings.tolerance = 1e-3;
    return s;
}

// Runs the pipeline and returns the InputError's message ("" when none).
std::string refusal(const RunOptions& opt) {
    RunResult r;
    try {
        run_pipeline(cornell(), opt, r);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

// Shooting without the stored matrix has no refinement, no checkpoint and no
// other solver: asking for one of them with --matrix-free is an error that
// says so (exit 2), not an option dropped in silence.
TEST(Pipeline, MatrixFreeRefusesWhatNeedsTheMatrix) {
    RunOptions base;
    base.settings = cornell().settings;
    base.settings.matrix_free = true;
    base.compute_sensors = false;
    RunOptions refine = base, checkpoint = base, jacobi = base;
    refine.settings.refine_passes = 1;
    checkpoint.checkpoint = ::testing::TempDir() + "pipeline_mf.ck";
    jacobi.settings.solver = SolverMethod::Jacobi;
    EXPECT_NE(refusal(refine).find("--refine"), std::string::npos) << refusal(refine);
    EXPECT_NE(refusal(checkpoint).find("--checkpoint"), std::string::npos) << refusal(checkpoint);
    EXPECT_NE(refusal(jacobi).find("--solver jacobi"), std::string::npos) << refusal(jacobi);
    EXPECT_EQ(refusal(base), "");  // shooting alone runs
}

// A refinement pass whose finer mesh's matrix would not fit the memory limit
// stops with a limit (exit 3) that names the pass, before computing it.
TEST(Pipeline, RefinementRechecksTheMemoryLimit) {
    Scene scene = cornell();
    RunOptions opt;
    opt.settings = scene.settings;
    opt.settings.refine_passes = 1;
    opt.compute_sensors = false;
    RunResult full;
    run_pipeline(scene, opt, full);
    ASSERT_EQ(full.refine_stats.size(), 1u);
    const RefineStats& rs = full.refine_stats[0];
    ASSERT_GT(rs.patches_after, rs.patches_before);
    size_t emitting = 0;
    for (const Rgb& e : full.mesh.exitance) emitting += !e.is_zero();
    const int rays = full.ff.rays_per_patch;
    const double before = estimate_form_factor_bytes(rs.patches_before, rays, emitting);
    const double after = estimate_form_factor_bytes(full.mesh.size(), rays, emitting);
    ASSERT_LT(before, after);
    opt.memory_limit = 0.5 * (before + after);
    RunResult limited;
    try {
        run_pipeline(scene, opt, limited);
        FAIL() << "the refined matrix (" << after << " B) was computed over the limit of "
               << opt.memory_limit;
    } catch (const LimitError& e) {
        EXPECT_NE(std::string(e.what()).find("refinement pass 1"), std::string::npos) << e.what();
    }
}

// The run's fingerprint (checkpoints, report.json run.fingerprint) follows a
// patch's facing: a polygon reversed (--fix-orientation, or an export wound
// the other way) keeps its area and centroid but sends its light elsewhere.
TEST(Pipeline, FingerprintFollowsAPatchsFacing) {
    Scene s = cornell();
    s.resolve_emission();
    MeshingOptions mo;
    mo.max_patch_area = s.settings.max_patch_area;
    PatchMesh m = mesh_scene(s, mo);
    ASSERT_GT(m.size(), 1u);
    const uint64_t before = checkpoint_fingerprint(m, s.settings);
    EXPECT_EQ(checkpoint_fingerprint(m, s.settings), before);
    m.normal[1] = -m.normal[1];
    EXPECT_NE(checkpoint_fingerprint(m, s.settings), before);
}

}  // namespace
namespace {

// A 4 x 4 x 3 room with a 1 m lamp in its ceiling and a table, every length
// times `s`, the lamp's flux unchanged; no max_patch_area.
std::string room_at_scale(double s) {
    auto v = [s](double x, double y, double z) {
        return "[" + std::to_string(x * s) + "," + std::to_string(y * s) + "," +
               std::to_string(z * s) + "]";
    };
    return R"({"radsim": 1, "name": "scaled",
      "materials": {"grey": {"reflectance": 0.5}, "lamp": {"emission": {"flux": 100}}},
      "surfaces": [
        {"box": {"min": )" +
           v(0, 0, 0) + R"(, "max": )" + v(4, 4, 3) +
           R"(}, "material": "grey", "faces": "inward"},
        {"box": {"min": )" +
           v(1, 1, 0) + R"(, "max": )" + v(2.2, 2, 0.75) + R"(}, "material": "grey"},
        {"polygon": [)" +
           v(1.5, 1.5, 2.99) + "," + v(1.5, 2.5, 2.99) + "," + v(2.5, 2.5, 2.99) + "," +
           v(2.5, 1.5, 2.99) + R"(], "material": "lamp"}],
      "sensors": [{"name": "p", "points": [[)" +
           std::to_string(3 * s) + "," + std::to_string(3 * s) + "," + std::to_string(0.8 * s) +
           R"(, 0, 0, 1]]}]})";
}

}  // namespace

// Defaults at any scale (issue 17): without max_patch_area the uniform mesh
// takes its patch size from the scene's mean free path, so the same room at
// a centimetre, a metre and a hundred metres is meshed alike (today's fixed
// 0.05 m² made 1 patch per wall of the small one and refused the large one),
// and its illuminance scales as 1 / s² exactly as the physics says.
TEST(Pipeline, TheDefaultMeshFollowsTheScenesScale) {
    size_t patches[3];
    double lux_s2[3], area[3];
    const double scales[3] = {0.01, 1, 100};
    for (int k = 0; k < 3; ++k) {
        Scene s = read_scene_text(room_at_scale(scales[k]), "scaled.json");
        RunResult r;
        RunOptions opt;
        opt.settings = s.settings;
        run_pipeline(s, opt, r);
        patches[k] = r.mesh.size();
        area[k] = r.patch_size.area / (scales[k] * scales[k]);
        lux_s2[k] = luminance_y(r.sensors[0][0].total()) * scales[k] * scales[k];
        std::printf("scale %g: %zu patches, patch area %.5g s² m², free path %.4g s m, E s² %.6g\n",
                    scales[k], patches[k], area[k], r.patch_size.mean_free_path / scales[k],
                    kLuminousEfficacy * lux_s2[k]);
        EXPECT_TRUE(r.patch_size.from_scene);
        EXPECT_FALSE(r.patch_size.budget);
        // Along the light of the ceiling lamp (light_free_path): 2.32 m, as
        // 4V/S of the room less the table (about 2.3 m), times the scale.
        EXPECT_NEAR(r.patch_size.mean_free_path / scales[k], 2.3, 0.2) << "scale " << scales[k];
    }
    for (int k : {0, 2}) {
        // The free path is measured with 16,384 rays on a trial mesh whose
        // snapping differs with the scale (a power-of-two grid): 0.4% apart.
        EXPECT_NEAR(area[k], area[1], 0.03 * area[1]) << "scale " << scales[k];
        EXPECT_NEAR(double(patches[k]), double(patches[1]), 0.03 * double(patches[1]))
            << "scale " << scales[k];
        EXPECT_NEAR(lux_s2[k], lux_s2[1], 0.01 * lux_s2[1]) << "scale " << scales[k];
    }
    // An edge of a twelfth of the free path: about 0.2 m in the 4 m room.
    EXPECT_NEAR(std::sqrt(area[1]), 2.3 / kEdgesPerFreePath, 0.02);
}

// The same 4 x 4 x 3 m room with a ceiling lamp, once as one inward box and
// once as an IFC export makes it (radsim.ifc): walls and slabs as 0.2 m
// solids, two-sided, their faces pressed against each other at the joints.
std::string room_of(bool solids) {
    const std::string lamp =
        R"({"polygon": [[1.5, 1.5, 2.99], [1.5, 2.5, 2.99], [2.5, 2.5, 2.99], [2.5, 1.5, 2.99]],
            "material": "lamp"})";
    std::string surfaces;
    if (!solids) {
        surfaces = R"({"box": {"min": [0, 0, 0], "max": [4, 4, 3]}, "material": "w",
                       "faces": "inward"})";
    } else {
        const char* boxes[6][2] = {
            {"[-0.2, -0.2, -0.2]", "[4.2, 4.2, 0]"}, {"[-0.2, -0.2, 3]", "[4.2, 4.2, 3.2]"},
            {"[-0.2, -0.2, 0]", "[4.2, 0, 3]"},      {"[-0.2, 4, 0]", "[4.2, 4.2, 3]"},
            {"[-0.2, 0, 0]", "[0, 4, 3]"},           {"[4, 0, 0]", "[4.2, 4, 3]"}};
        for (auto& b : boxes)
            surfaces += std::string(R"({"box": {"min": )") + b[0] + R"(, "max": )" + b[1] +
                        R"(}, "material": "w"}, )";
    }
    return R"({"radsim": 1, "materials": {"w": {"reflectance": 0.5, "two_sided": true},
               "lamp": {"emission": {"exitance": 100}}},
               "surfaces": [)" +
           surfaces + (solids ? "" : ", ") + lamp + "]}";
}

// The default patch size is the light's length scale, not the solids': the
// room of solids gets the patch area of the plain room. Measured by area
// over the surfaces (mean_free_path), its rays inside the walls and out of
// the joints read under 0.6 of the room's length (0.92 m with a point lamp
// made 54,686 patches where about 17,000 do); along the light both read the same.
TEST(Pipeline, ARoomOfTwoSidedSolidsIsMeshedForItsLightAsThePlainRoom) {
    Scene plain = read_scene_text(room_of(false), "plain.json");
    Scene solids = read_scene_text(room_of(true), "solids.json");
    const PatchSize a = uniform_patch_area(plain, plain.settings);
    const PatchSize b = uniform_patch_area(solids, solids.settings);
    std::printf("free path: plain %.4g m, solids %.4g m; patch area %.4g, %.4g m²\n",
                a.mean_free_path, b.mean_free_path, a.area, b.area);
    // The room's mean chord, 4V/S = 2.4 m (Cauchy), from the points the light reaches.
    EXPECT_NEAR(a.mean_free_path, 2.4, 0.15);
    EXPECT_NEAR(b.mean_free_path, a.mean_free_path, 0.03 * a.mean_free_path);
    EXPECT_NEAR(b.area, a.area, 0.06 * a.area);
    EXPECT_FALSE(b.budget);
    // What the area estimate reads on the room of solids.
    MeshingOptions mo;
    mo.max_patch_area = 0.04;
    mo.warn = false;
    const double by_area = mean_free_path(SceneGeometry(mesh_scene(solids, mo)), 16384, 1);
    EXPECT_LT(by_area, 0.6 * a.mean_free_path);
}

}  // namespace radsim
