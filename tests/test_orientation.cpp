// The orientation check (solvers/radiosity/orientation.h): a closed room with
// a lamp whose ceiling is wound the wrong way (facing up, out of the room)
// takes all the light that reaches it on its back, and says so; the same room
// wound correctly, or with a two-sided ceiling, says nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "pipeline/pipeline.h"
#include "solvers/radiosity/orientation.h"
#include "test_util.h"

namespace radsim {
namespace {

enum class Ceiling { Right, Wrong, WrongTwoSided };

// A 4 x 4 x 3 m closed room (walls and floor grey 0.5, ceiling 0.7) and a
// 1 x 1 m lamp 5 cm under the ceiling's centre, facing down (or up).
Scene room(Ceiling ceiling, bool lamp_up = false) {
    Scene s;
    int wall = test::grey(s, "wall", 0.5);
    int ceil = test::grey(s, "ceiling", 0.7, 0, ceiling == Ceiling::WrongTwoSided);
    int lamp = test::grey(s, "lamp", 0.0, 100);
    s.add_box({0, 0, 0}, {4, 4, 3}, wall, true, "room");
    auto top = std::find_if(s.polygons.begin(), s.polygons.end(), [](const InputPolygon& p) {
        return p.origin.find("(face +z)") != std::string::npos;
    });
    top->material = ceil;
    if (ceiling != Ceiling::Right) std::reverse(top->vertices.begin(), top->vertices.end());
    s.polygons.push_back(test::rect_z(1.5, 1.5, 2.5, 2.5, 2.95, lamp_up, lamp));
    s.resolve_emission();
    s.settings.max_patch_area = 0.25;
    s.settings.rays_per_patch = 512;
    s.settings.tolerance = 1e-6;
    return s;
}

void run(const Scene& s, RunResult& r) {
    RunOptions opt;
    opt.settings = s.settings;
    opt.compute_sensors = false;
    run_pipeline(s, opt, r);
}

const MaterialOrientation* find(const Orientation& o, int material) {
    for (auto& m : o.materials)
        if (m.material == material) return &m;
    return nullptr;
}

int material(const Scene& s, const std::string& name) {
    for (size_t k = 0; k < s.materials.size(); ++k)
        if (s.materials[k].name == name) return int(k);
    return -1;
}

// Wound the wrong way, the ceiling's front faces out of the room, where
// nothing is: all the light that reaches it lands on its back (share exactly
// 1). The back power of all patches (the ceiling's, and the lamp's top) closes
// the energy balance: emitted = sum_j A_j (1 - rho_j) H_j + back power + escaped.
TEST(Orientation, InsideOutCeilingIsNamed) {
    const Scene s = room(Ceiling::Wrong);
    RunResult r;
    run(s, r);
    const Orientation& o = r.orientation;
    const MaterialOrientation* c = find(o, material(s, "ceiling"));
    ASSERT_NE(c, nullptr);
    EXPECT_TRUE(c->suspect);
    EXPECT_DOUBLE_EQ(c->back_share, 1.0);
    EXPECT_EQ(c->front_W, 0.0);
    EXPECT_EQ(c->regions, 1);
    EXPECT_NEAR(c->area_m2, 16.0, 1e-9);
    const BackLight light = back_light(r.mesh, r.ff, r.solution.radiosity, r.solution.irradiance);
    double front_absorbed = 0, back = 0;
    for (size_t i = 0; i < r.mesh.size(); ++i) {
        front_absorbed += (1 - r.mesh.reflectance[i].r) * light.front_W[i];
        back += light.back_W[i];
    }
    EXPECT_NEAR(o.emitted_W, 100.0, 1e-9);
    EXPECT_NEAR(back, o.emitted_W - front_absorbed - r.energy.escaped, 1e-5 * o.emitted_W);
    // The lamp's top sees little but the ceiling's dark back: nearly all is the ceiling's.
    EXPECT_GE(back, c->back_W);
    EXPECT_NEAR(c->back_W, back, 0.01 * back);
    // The room reads darker than it would: the ceiling reflects nothing.
    EXPECT_GT(c->back_W, 0.05 * o.emitted_W);
    // Only the ceiling is suspect; the lamp faces down, its light lands on fronts.
    EXPECT_EQ(o.suspects(), 1u);
    for (auto& e : o.emitters) EXPECT_FALSE(e.suspect);
}

TEST(Orientation, RightWoundRoomSaysNothing) {
    const Scene s = room(Ceiling::Right);
    RunResult r;
    run(s, r);
    EXPECT_EQ(r.orientation.suspects(), 0u);
    EXPECT_EQ(find(r.orientation, material(s, "ceiling")), nullptr);
    EXPECT_EQ(find(r.orientation, material(s, "wall")), nullptr);
    EXPECT_NEAR(r.orientation.emitted_W, 100.0, 1e-9);
}

// A two-sided material has a twin patch for its back: no ray ever hits a back
// there, so it is never warned about, however it is wound.
TEST(Orientation, TwoSidedMaterialIsNeverWarnedAbout) {
    const Scene s = room(Ceiling::WrongTwoSided);
    RunResult r;
    run(s, r);
    EXPECT_EQ(r.orientation.suspects(), 0u);
    EXPECT_EQ(find(r.orientation, material(s, "ceiling")), nullptr);
}

// A lamp facing up into the inside-out ceiling sends most of its light into
// the ceiling's back: the emitter is named with the share of its rays that
// hit backs (the factor from the 1 x 1 m lamp to the 4 x 4 m ceiling 5 cm
// above, about 0.95), and the ceiling too.
TEST(Orientation, LampIntoInsideOutCeilingIsNamed) {
    const Scene s = room(Ceiling::Wrong, true);
    RunResult r;
    run(s, r);
    const Orientation& o = r.orientation;
    ASSERT_EQ(o.emitters.size(), 1u);
    EXPECT_EQ(o.emitters[0].material, material(s, "lamp"));
    EXPECT_TRUE(o.emitters[0].suspect);
    EXPECT_GT(o.emitters[0].back_share, 0.9);
    EXPECT_LT(o.emitters[0].back_share, 1.0);
    EXPECT_NEAR(o.emitters[0].emitted_W, 100.0, 1e-9);
    const MaterialOrientation* c = find(o, material(s, "ceiling"));
    ASSERT_NE(c, nullptr);
    EXPECT_TRUE(c->suspect);
    EXPECT_DOUBLE_EQ(c->back_share, 1.0);
}

}  // namespace
}  // namespace radsim
