// The solve pipeline (pipeline/pipeline.h): what it refuses rather than
// silently ignores, and the limits it checks before each stage.
#include <gtest/gtest.h>

#include <string>

#include "core/error.h"
#include "core/scene_reader.h"
#include "pipeline/checkpoint.h"
#include "pipeline/pipeline.h"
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
}  // namespace radsim
