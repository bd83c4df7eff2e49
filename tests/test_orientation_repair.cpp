// The orientation repair (meshing/orientation_repair.h, --fix-orientation):
// a ceiling wound the wrong way is turned back and the room then reads what
// the correctly wound room reads; closed solids end outward, rooms inward; a
// luminaire facing into its housing is turned out of it; and without the
// setting nothing changes.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "core/photometry.h"
#include "core/scene_reader.h"
#include "meshing/orientation_repair.h"
#include "pipeline/pipeline.h"
#include "test_util.h"

namespace radsim {
namespace {

InputPolygon& face(Scene& s, size_t first, const char* which) {
    for (size_t k = first; k < s.polygons.size(); ++k)
        if (s.polygons[k].origin.find(which) != std::string::npos) return s.polygons[k];
    throw std::runtime_error(which);
}

void reverse(InputPolygon& p) { std::reverse(p.vertices.begin(), p.vertices.end()); }

// The volume the polygons [first, first + count) bound: positive when they face out.
double signed_volume(const Scene& s, size_t first, size_t count) {
    double v = 0;
    for (size_t k = first; k < first + count; ++k) {
        const std::vector<Vec3>& p = s.polygons[k].vertices;
        for (size_t j = 1; j + 1 < p.size(); ++j) v += dot(p[0], cross(p[j], p[j + 1])) / 6;
    }
    return v;
}

// A 4 x 4 x 3 m closed room (walls and floor grey 0.5, ceiling 0.7) with a
// 1 x 1 m lamp 5 cm under the ceiling's centre facing down, and probes 0.8 m
// above the floor and on a wall.
Scene room(bool ceiling_wrong) {
    Scene s;
    int wall = test::grey(s, "wall", 0.5);
    int ceil = test::grey(s, "ceiling", 0.7);
    int lamp = test::grey(s, "lamp", 0.0, 100);
    s.add_box({0, 0, 0}, {4, 4, 3}, wall, true, "room");
    InputPolygon& top = face(s, 0, "(face +z)");
    top.material = ceil;
    if (ceiling_wrong) reverse(top);
    s.polygons.push_back(test::rect_z(1.5, 1.5, 2.5, 2.5, 2.95, false, lamp));
    SensorSet set;
    set.name = "work";
    for (double x : {0.5, 2.0, 3.5}) set.points.push_back({{x, 1.0, 0.8}, {0, 0, 1}});
    set.points.push_back({{0.01, 2.0, 1.5}, {1, 0, 0}});
    s.sensor_sets.push_back(set);
    s.resolve_emission();
    s.settings.max_patch_area = 0.25;
    s.settings.rays_per_patch = 256;
    s.settings.sensor_rays = 256;
    s.settings.tolerance = 1e-6;
    return s;
}

void run(const Scene& s, bool fix, RunResult& r) {
    RunOptions opt;
    opt.settings = s.settings;
    opt.settings.fix_orientation = fix;
    run_pipeline(s, opt, r);
}

std::vector<double> lux(const RunResult& r) {
    std::vector<double> out;
    for (auto& x : r.sensors[0]) out.push_back(to_photometric(x.total()));
    return out;
}

const RepairedGroup* group(const OrientationRepair& rep, const Scene& s, const std::string& m) {
    for (auto& g : rep.groups)
        if (s.materials[size_t(g.material)].name == m) return &g;
    return nullptr;
}

// The brief's case: the ceiling of a closed room wound out of it. Without the
// repair the probes read low and the check suspects the ceiling; with it the
// ceiling is reversed back, the mesh is the correctly wound room's, and with
// the same seed the probes read exactly what that room's read.
TEST(OrientationRepair, InsideOutCeilingOfClosedRoomIsTurnedBack) {
    const Scene right = room(false), wrong = room(true);
    RunResult r_right, r_wrong, r_fixed;
    run(right, false, r_right);
    run(wrong, false, r_wrong);
    run(wrong, true, r_fixed);
    const std::vector<double> l_right = lux(r_right), l_wrong = lux(r_wrong),
                              l_fixed = lux(r_fixed);
    EXPECT_GE(r_wrong.orientation.suspects(), 1u);  // the warning fires
    for (size_t k = 0; k < l_right.size(); ++k) {
        EXPECT_LT(l_wrong[k], 0.95 * l_right[k]) << k;
        EXPECT_NEAR(l_fixed[k], l_right[k], 1e-9 * l_right[k]) << k;
    }
    EXPECT_FALSE(r_wrong.repaired);
    ASSERT_TRUE(r_fixed.repaired);
    EXPECT_EQ(r_fixed.orientation.suspects(), 0u);
    ASSERT_EQ(r_fixed.repair.groups.size(), 1u);
    const RepairedGroup& g = r_fixed.repair.groups[0];
    EXPECT_EQ(wrong.materials[size_t(g.material)].name, "ceiling");
    EXPECT_EQ(g.polygons, 1u);
    EXPECT_EQ(g.regions, 1);
    EXPECT_NEAR(g.area_m2, 16.0, 1e-9);
    // The room encloses the lamp, so it faces in; the ceiling is the one
    // face that disagreed with the rest of the closed box.
    EXPECT_EQ(g.reason, RepairReason::Consistency);
}

// A closed box of one emitting material (exitance E, reflectance rho) has
// B = E / (1 - rho) everywhere (design.md, "Tests that prove physics"): with
// its ceiling turned out the probe inside reads low, repaired it reads the
// closed form.
TEST(OrientationRepair, ClosedEmittingBoxReadsItsClosedFormOnceRepaired) {
    Scene s;
    const double E = 10, rho = 0.5;
    int m = test::grey(s, "glow", rho, E);
    s.add_box({0, 0, 0}, {2, 2, 2}, m, true, "box");
    reverse(face(s, 0, "(face +z)"));
    SensorSet set;
    set.name = "centre";
    set.points.push_back({{1, 1, 1}, {0, 0, 1}});
    set.points.push_back({{1, 1, 1}, {0, 0, -1}});
    s.sensor_sets.push_back(set);
    s.resolve_emission();
    s.settings.max_patch_area = 0.1;
    s.settings.rays_per_patch = 256;
    s.settings.sensor_rays = 512;
    s.settings.tolerance = 1e-6;
    RunResult before, after;
    run(s, false, before);
    run(s, true, after);
    const double exact = E / (1 - rho);
    for (size_t k = 0; k < 2; ++k) {
        EXPECT_LT(before.sensors[0][k].total().r, 0.9 * exact) << k;
        EXPECT_NEAR(after.sensors[0][k].total().r, exact, 0.01 * exact) << k;
    }
    ASSERT_EQ(after.repair.groups.size(), 1u);
    EXPECT_EQ(after.repair.groups[0].polygons, 1u);
}

// A cube wound inside out stands in the closed room: it ends outward (a
// solid), and the room, which encloses the lamp, stays inward.
TEST(OrientationRepair, ClosedSolidEndsOutwardAndRoomStaysInward) {
    Scene s = room(false);
    const int block = test::grey(s, "block", 0.6);
    const size_t first = s.polygons.size();
    s.add_box({0.5, 0.5, 0}, {1.2, 1.2, 0.7}, block, false, "cube");
    for (size_t k = first; k < first + 6; ++k) reverse(s.polygons[k]);
    reverse(face(s, first, "cube (face +x)"));  // and one face against the others
    EXPECT_LT(signed_volume(s, 0, 6), 0);       // the room faces in
    const OrientationRepair rep = repair_orientation(s, 1);
    EXPECT_GT(signed_volume(s, first, 6), 0);  // the cube faces out
    EXPECT_LT(signed_volume(s, 0, 6), 0);      // the room still faces in
    const RepairedGroup* g = group(rep, s, "block");
    ASSERT_NE(g, nullptr);
    EXPECT_EQ(g->reason, RepairReason::ClosedSolid);
    EXPECT_EQ(g->polygons, 5u);
    EXPECT_EQ(g->regions, 5);
    EXPECT_NEAR(g->area_m2, 4 * 0.49 + 0.49, 1e-9);
    EXPECT_EQ(rep.groups.size(), 1u);
    EXPECT_GE(rep.closed_components, 2u);
}

// A room drawn as an outward box (every face wound out) around its lamp is
// turned to face in: it encloses a luminaire.
TEST(OrientationRepair, OutwardBoxAroundALampBecomesAnInwardRoom) {
    Scene s = room(false);
    for (size_t k = 0; k < 6; ++k) reverse(s.polygons[k]);
    const OrientationRepair rep = repair_orientation(s, 1);
    EXPECT_LT(signed_volume(s, 0, 6), 0);
    ASSERT_EQ(rep.groups.size(), 2u);  // the walls and the ceiling
    for (auto& g : rep.groups) EXPECT_EQ(g.reason, RepairReason::ClosedRoom);
    EXPECT_EQ(rep.reversed_polygons, 6u);
}

// The bundled Cornell box (an inward room, open at the front, with two
// blocks) is wound right: the repair reverses nothing.
TEST(OrientationRepair, CornellBoxIsLeftAsItIs) {
    Scene s = read_scene_file(test::source_path("data/cornell-box/scene.json"));
    const Scene before = s;
    const OrientationRepair rep = repair_orientation(s, 1);
    EXPECT_EQ(rep.reversed_polygons, 0u);
    EXPECT_TRUE(rep.groups.empty());
    for (size_t k = 0; k < s.polygons.size(); ++k)
        EXPECT_TRUE(s.polygons[k].vertices == before.polygons[k].vertices) << k;
}

// An open room (no wall at y = 0) whose ceiling is wound against the rest:
// the component faces the lamp's light, and the ceiling is turned to agree
// with the walls it shares edges with. A loose ceiling tile over the lamp,
// wound up, gets none of the downlight's direct light and faces the side it
// sees the lamp from.
TEST(OrientationRepair, OpenSurfacesFaceTheLight) {
    Scene s = room(true);
    s.polygons.erase(std::find_if(s.polygons.begin(), s.polygons.end(), [](auto& p) {
        return p.origin.find("(face -y)") != std::string::npos;
    }));
    const int tile = test::grey(s, "tile", 0.8);
    s.polygons.push_back(test::rect_z(1.0, 1.0, 3.0, 3.0, 2.98, true, tile));
    const OrientationRepair rep = repair_orientation(s, 1);
    EXPECT_EQ(rep.closed_components, 0u);
    const RepairedGroup* c = group(rep, s, "ceiling");
    ASSERT_NE(c, nullptr);
    EXPECT_EQ(c->reason, RepairReason::Consistency);
    EXPECT_LT(polygon_normal(face(s, 0, "(face +z)").vertices).z, -0.99);
    const RepairedGroup* t = group(rep, s, "tile");
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(t->reason, RepairReason::FacesLight);
    EXPECT_LT(polygon_normal(s.polygons.back().vertices).z, -0.99);
    EXPECT_EQ(group(rep, s, "wall"), nullptr);
    EXPECT_EQ(group(rep, s, "lamp"), nullptr);
}

// A luminaire modelled as a closed housing (0.6 x 0.6 x 0.1 m, 10 cm under
// the ceiling) with its emitting panel drawn on the housing's bottom but facing
// up, into it: all its light lands on the housing's inner backs. The repair
// turns the panel out of the housing (the housing is a solid, already
// outward), and the room then reads what the right panel gives.
TEST(OrientationRepair, LampFacingIntoItsHousingIsTurnedOut) {
    auto scene = [](bool panel_up) {
        Scene s = room(false);
        s.polygons.pop_back();  // the room's own lamp
        const int housing = test::grey(s, "housing", 0.6);
        const int panel = s.find_material("lamp");
        s.add_box({1.7, 1.7, 2.8}, {2.3, 2.3, 2.9}, housing, false, "housing");
        s.polygons.push_back(test::rect_z(1.75, 1.75, 2.25, 2.25, 2.8, false, panel));
        if (panel_up) reverse(s.polygons.back());
        s.resolve_emission();
        return s;
    };
    const Scene right = scene(false), wrong = scene(true);
    RunResult r_right, r_wrong, r_fixed;
    run(right, false, r_right);
    run(wrong, false, r_wrong);
    run(wrong, true, r_fixed);
    ASSERT_FALSE(r_wrong.orientation.emitters.empty());
    EXPECT_TRUE(r_wrong.orientation.emitters[0].suspect);
    ASSERT_EQ(r_fixed.repair.groups.size(), 1u);
    EXPECT_EQ(r_fixed.repair.groups[0].reason, RepairReason::Luminaire);
    EXPECT_EQ(wrong.materials[size_t(r_fixed.repair.groups[0].material)].name, "lamp");
    EXPECT_EQ(r_fixed.orientation.suspects(), 0u);
    const std::vector<double> l_right = lux(r_right), l_wrong = lux(r_wrong),
                              l_fixed = lux(r_fixed);
    for (size_t k = 0; k < l_right.size(); ++k) {
        EXPECT_LT(l_wrong[k], 0.1 * l_right[k]) << k;
        EXPECT_NEAR(l_fixed[k], l_right[k], 1e-9 * l_right[k]) << k;
    }
}

// Without the setting the scene goes to the mesher untouched.
TEST(OrientationRepair, WithoutTheSettingNothingChanges) {
    const Scene s = room(true);
    RunResult r;
    const Scene same = repaired_scene(s, s.settings, r);
    EXPECT_FALSE(r.repaired);
    EXPECT_TRUE(r.timings.empty());
    for (size_t k = 0; k < s.polygons.size(); ++k)
        EXPECT_TRUE(s.polygons[k].vertices == same.polygons[k].vertices) << k;
}

}  // namespace
}  // namespace radsim
