// Meshing: patches no larger than asked, well shaped, area preserved, and
// robust on the degenerate input real exports carry.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <functional>
#include <new>
#include <string>

#include "core/polygon2.h"
#include "core/progress.h"
#include "core/scene_reader.h"
#include "meshing/region_mesher.h"
#include "test_util.h"

using namespace radsim;

namespace {

void expect_good_mesh(const PatchMesh& m, const MeshingStats& st, double max_area,
                      double expected_area) {
    ASSERT_GT(m.size(), 0u);
    for (size_t i = 0; i < m.size(); ++i) {
        EXPECT_LE(m.area[i], max_area * (1 + 1e-9)) << "patch " << i;
        EXPECT_GT(m.area[i], 0.0);
        EXPECT_NEAR(length(m.normal[i]), 1.0, 1e-12);
    }
    // Vertices snap to a grid of about 1e-7 of the scene size, which bounds the area change.
    EXPECT_NEAR(st.mesh_area, expected_area, 1e-6 * expected_area);
    EXPECT_EQ(st.fallback_regions, 0u);
}

}  // namespace

TEST(Meshing, SquareMeetsTargetAreaAndAngles) {
    Scene s;
    int m = test::grey(s, "w", 0.5);
    s.add_polygon(test::rect_z(0, 0, 3, 2, 0, true, m));
    MeshingOptions mo;
    mo.max_patch_area = 0.05;
    MeshingStats st;
    PatchMesh mesh = mesh_scene(s, mo, &st);
    expect_good_mesh(mesh, st, 0.05, 6.0);
    EXPECT_GT(st.min_angle_deg, 20.0);
    EXPECT_LT(mesh.size(), 4 * 6.0 / 0.05);
}

// The command line's progress line (cli/progress_display.cpp) shows meshing
// as regions done of regions found, from core/progress.h.
TEST(Meshing, ReportsRegionsDoneToTheProgressLine) {
    Scene s;
    int m = test::grey(s, "w", 0.5);
    s.add_box({0, 0, 0}, {2, 1.5, 1}, m, true, "box");
    MeshingOptions mo;
    mo.max_patch_area = 0.1;
    progress_begin("before", 0);
    PatchMesh mesh = mesh_scene(s, mo, nullptr);
    ASSERT_GT(mesh.size(), 0u);
    EXPECT_STREQ(progress().stage.load(), "meshing");
    EXPECT_EQ(progress().total.load(), 6u);  // the box's six faces
    EXPECT_EQ(progress().done.load(), 6u);
}

TEST(Meshing, NonConvexPolygonAndHole) {
    Scene s;
    int m = test::grey(s, "w", 0.5);
    // An L shape.
    s.add_polygon({{{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}}, m, "L"});
    MeshingOptions mo;
    mo.max_patch_area = 0.02;
    MeshingStats st;
    PatchMesh mesh = mesh_scene(s, mo, &st);
    expect_good_mesh(mesh, st, 0.02, 3.0);
    // No patch centroid in the missing quadrant.
    for (auto& c : mesh.centroid) EXPECT_FALSE(c.x > 1 + 1e-9 && c.y > 1 + 1e-9);
}

TEST(Meshing, RepairsOverlapsSliversAndDuplicates) {
    // Real-export defects: two overlapping coplanar copies, a sliver fan with
    // T-junctions, a zero-area face and duplicate vertices: the union is meshed once.
    Scene s;
    int m = test::grey(s, "w", 0.5);
    s.add_polygon(test::rect_z(0, 0, 1, 1, 0, true, m));
    s.add_polygon(test::rect_z(0, 0, 1, 1, 0, true, m));      // exact duplicate
    s.add_polygon(test::rect_z(0.5, 0, 1.5, 1, 0, true, m));  // overlaps half
    for (int k = 0; k < 50; ++k) {                            // slivers along y = 1..1.001
        double x0 = 1.5 * k / 50, x1 = 1.5 * (k + 1) / 50;
        s.add_polygon({{{x0, 1, 0}, {x1, 1, 0}, {x1, 1.001, 0}}, m, "sliver"});
        s.add_polygon({{{x0, 1, 0}, {x1, 1.001, 0}, {x0, 1.001, 0}}, m, "sliver"});
    }
    s.add_polygon({{{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0.5, 0, 0}}, m, "degenerate"});
    MeshingOptions mo;
    mo.max_patch_area = 0.01;
    MeshingStats st;
    PatchMesh mesh = mesh_scene(s, mo, &st);
    expect_good_mesh(mesh, st, 0.01, 1.5 * 1.001);
    EXPECT_EQ(st.regions, 1u);
}

TEST(Meshing, OppositeFacesStayApartAndTwoSidedGetsTwins) {
    Scene s;
    int one = test::grey(s, "one", 0.5);
    int two = test::grey(s, "two", 0.5, 0.0, true);
    s.add_polygon(test::rect_z(0, 0, 1, 1, 0, true, one));
    s.add_polygon(test::rect_z(0, 0, 1, 1, 0, false, one));  // the back of the same sheet
    s.add_polygon(test::rect_z(0, 0, 1, 1, 1, true, two));
    MeshingOptions mo;
    mo.max_patch_area = 0.1;
    MeshingStats st;
    PatchMesh mesh = mesh_scene(s, mo, &st);
    EXPECT_EQ(st.regions, 3u);
    size_t twins = 0;
    for (size_t i = 0; i < mesh.size(); ++i) {
        if (mesh.twin[i] >= 0) {
            EXPECT_EQ(mesh.twin[mesh.twin[i]], int(i));
            EXPECT_NEAR(dot(mesh.normal[i], mesh.normal[mesh.twin[i]]), -1.0, 1e-12);
            twins += mesh.is_twin[i];
        }
    }
    EXPECT_GT(twins, 0u);
    EXPECT_EQ(mesh.geom_patch.size(), mesh.size() - twins);
}

TEST(Meshing, FzkHausKeepsItsArea) {
    Scene s = read_scene_file(test::source_path("data/fzk-haus/scene.json"));
    MeshingOptions mo;
    mo.max_patch_area = 0.25;
    MeshingStats st;
    PatchMesh mesh = mesh_scene(s, mo, &st);
    EXPECT_GT(mesh.size(), 1000u);
    for (size_t i = 0; i < mesh.size(); ++i) ASSERT_LE(mesh.area[i], 0.25 * (1 + 1e-9));
    // The union of each region loses only what overlapped within it, or what a
    // coincident surface of another product covers (1.8% here: slab edges flush
    // with wall faces, rafters on the roof); the mesh covers the rest.
    EXPECT_NEAR(st.mesh_area, st.region_area, 1e-6 * st.region_area);
    EXPECT_GT(st.covered_area, 0.01 * st.input_area);
    EXPECT_LT(st.covered_area, 0.03 * st.input_area);
    EXPECT_NEAR(st.region_area + st.covered_area, st.input_area, 1e-3 * st.input_area)
        << "input " << st.input_area << " m², regions " << st.region_area << " m², covered "
        << st.covered_area;
}

#include "meshing/adaptive_refine.h"

TEST(AdaptiveRefine, SplitsOnlyWhereTheRadiosityVaries) {
    Scene s;
    int m = test::grey(s, "w", 0.5);
    int two = test::grey(s, "t", 0.5, 0.0, true);
    s.add_polygon(test::rect_z(0, 0, 2, 1, 0, true, m));
    s.add_polygon(test::rect_z(0, 2, 1, 3, 0, true, two));
    MeshingOptions mo;
    mo.max_patch_area = 0.05;
    MeshingStats st;
    PatchMesh mesh = mesh_scene(s, mo, &st);
    // Uniform radiosity: nothing to refine.
    std::vector<Rgb> flat(mesh.size(), Rgb(1.0));
    RefineStats rs;
    PatchMesh same = refine_patches(mesh, flat, RefineOptions{}, &rs);
    EXPECT_EQ(rs.split_edges, 0u);
    EXPECT_EQ(same.size(), mesh.size());
    // A step at x = 1 on the first rectangle: only patches next to it are split.
    std::vector<Rgb> step(mesh.size());
    for (size_t i = 0; i < mesh.size(); ++i) step[i] = Rgb(mesh.centroid[i].x < 1 ? 1.0 : 0.1);
    PatchMesh fine = refine_patches(mesh, step, RefineOptions{}, &rs);
    EXPECT_GT(rs.split_edges, 0u);
    EXPECT_GT(fine.size(), mesh.size());
    EXPECT_NEAR(fine.total_area(), mesh.total_area(), 1e-9 * mesh.total_area());
    for (size_t i = 0; i < fine.size(); ++i) {
        EXPECT_GT(fine.area[i], 0.0);
        if (fine.centroid[i].x < 0.6 || fine.centroid[i].x > 1.4) {
            // Far from the step the patches are as large as before.
            EXPECT_GT(fine.area[i], 0.05 / 16)
                << "patch " << i << " at " << to_string(fine.centroid[i]);
        }
        if (fine.twin[i] >= 0) {
            EXPECT_EQ(fine.twin[fine.twin[i]], int(i));
            EXPECT_NEAR(fine.area[i], fine.area[fine.twin[i]], 1e-15);
        }
    }
    // The two-sided rectangle was not refined: it keeps its twins one for one.
    size_t twins_before = mesh.size() - mesh.geom_patch.size(),
           twins_after = fine.size() - fine.geom_patch.size();
    EXPECT_EQ(twins_after, twins_before);
}

// Every patch of `material` lies wholly inside the convex outline `q`
// (counter-clockwise seen from above) or wholly outside it, within the
// snapping grid (1e-7 of the scene; 1e-6 m² of cross product is 2 µm), and
// there are patches of both kinds.
void expect_patches_split_by(const PatchMesh& m, int material, const std::array<Vec3, 4>& q) {
    auto inside = [&](const Vec3& p) {  // > 0 inside: the smallest edge cross product
        double sign = 1e300;
        for (size_t k = 0; k < 4; ++k) {
            const Vec3 e = q[(k + 1) % 4] - q[k], d = p - q[k];
            sign = std::min(sign, e.x * d.y - e.y * d.x);
        }
        return sign;
    };
    int in = 0, out = 0;
    for (size_t i = 0; i < m.size(); ++i) {
        if (m.material[i] != material) continue;
        const double centre = inside(m.centroid[i]);
        (centre > 0 ? in : out)++;
        for (int k = 0; k < 3; ++k) {
            const double v = inside(m.vertex(uint32_t(i), k));
            if (centre > 0)
                EXPECT_GE(v, -1e-6) << "patch " << i << " inside the outline reaches outside";
            else
                EXPECT_LE(v, 1e-6) << "patch " << i << " outside the outline reaches inside";
        }
    }
    EXPECT_GT(in, 0);
    EXPECT_GT(out, 0);
}

// A 0.5 m block (sides only) on a 2 m floor, turned by 30°, its sides from
// z = `bottom` to 0.5 m: every floor patch must lie wholly under the block or
// wholly outside it, else its radiosity averages the lit floor and the dark
// part beneath (and the light it sends out from its buried part is lost).
void expect_floor_split_by_block(double bottom, size_t contacts) {
    Scene s;
    int floor = test::grey(s, "floor", 0.5), block = test::grey(s, "block", 0.5);
    s.add_polygon(test::rect_z(0, 0, 2, 2, 0, true, floor));
    const auto foot = test::turned_square(1, 1, 0, 0.25, M_PI / 6);
    test::add_block_sides(s, foot, bottom, 0.5, block);
    MeshingOptions mo;
    mo.max_patch_area = 0.02;
    MeshingStats st;
    PatchMesh m = mesh_scene(s, mo, &st);
    EXPECT_EQ(st.contact_edges, contacts);
    expect_patches_split_by(m, floor, foot);
    for (size_t i = 0; i < m.size();
         ++i) {  // and no side patch reaches both above and below the floor
        if (m.material[i] != block) continue;
        const bool above = m.centroid[i].z > 0;
        for (int k = 0; k < 3; ++k)
            if (above)
                EXPECT_GE(m.vertex(uint32_t(i), k).z, -1e-6) << "side patch " << i;
            else
                EXPECT_LE(m.vertex(uint32_t(i), k).z, 1e-6) << "side patch " << i;
    }
    expect_good_mesh(m, st, 0.02, 4 + 4 * 0.5 * (0.5 - bottom));
}

TEST(Meshing, NoFloorPatchStraddlesTheFootOfABlock) {
    // The block stands on the floor: its four bottom edges lie in the floor's plane.
    expect_floor_split_by_block(0, 4);
}

TEST(Meshing, NoFloorPatchStraddlesABlockThatPassesThroughIt) {
    // The block goes 0.3 m through the floor (a wall through a slab, a column
    // through a floor: IFC products overlap like this): its sides cross the
    // floor's plane along the outline of the part of the floor it buries.
    // The floor in turn crosses the sides: their parts below it get their own
    // patches. Four lines on the floor, one on each side.
    expect_floor_split_by_block(-0.3, 8);
}

TEST(Meshing, ALampCloseUnderACeilingOutlinesTheCeilingsPatches) {
    // A 0.5 m lamp 1 cm under a 2 m ceiling, turned by 30°: the ceiling above
    // it sees only the lamp's back, the rest sees the room. No ceiling patch
    // may straddle the lamp's outline cast onto the ceiling.
    Scene s;
    int ceiling = test::grey(s, "ceiling", 0.7), lamp = test::grey(s, "lamp", 0, 100);
    s.add_polygon(test::rect_z(0, 0, 2, 2, 1, false, ceiling));
    // The lamp as two triangles, as exports give it: their shared diagonal is
    // inside the lamp, not an outline.
    const auto corner = test::turned_square(1, 1, 0.99, 0.25, M_PI / 6);
    for (const std::array<int, 3>& t :
         {std::array<int, 3>{0, 3, 2}, std::array<int, 3>{0, 2, 1}}) {  // facing down
        InputPolygon p;
        p.vertices = {corner[size_t(t[0])], corner[size_t(t[1])], corner[size_t(t[2])]};
        p.material = lamp;
        p.origin = "lamp";
        s.add_polygon(p);
    }
    MeshingOptions mo;
    mo.max_patch_area = 0.02;
    MeshingStats st;
    PatchMesh m = mesh_scene(s, mo, &st);
    EXPECT_EQ(st.contact_edges, 4u);
    expect_patches_split_by(m, ceiling, corner);
    expect_good_mesh(m, st, 0.02, 4 + 0.25);
}

TEST(Meshing, ContactsAcrossThinSliversEndAndKeepTheArea) {
    // Two regions of the FZK-Haus' stair (thin slivers, 2 cm by 3.5 m, two
    // triangles each) with the outlines of the treads that pass through them,
    // exactly as the mesher hands them over. Refining the slivers with these
    // contact edges inside made CGAL's refiner step without end (the first)
    // and construct a non-finite point, a SIGFPE in GMP (the second).
    struct Case {
        std::vector<Ring2> rings;
        std::vector<std::array<Vec2, 2>> contacts;
    };
    const std::vector<Case> cases = {
        {{{{3.916351318359375, 0.54417228698730469},
           {1.0603656768798828, -1.4791278839111328},
           {1.0717868804931641, -1.4950580596923828}},
          {{3.916351318359375, 0.54417228698730469},
           {3.9049301147460938, 0.56010055541992188},
           {1.0603656768798828, -1.4791278839111328}}},
         {{{{1.1551876068115234, -1.4111518859863281}, {1.1662216186523438, -1.4265422821044922}}},
          {{{1.1662216186523438, -1.4265422821044922}, {1.1774368286132812, -1.4421882629394531}}},
          {{{1.2149848937988281, -1.3915843963623047}, {1.2039527893066406, -1.3761940002441406}}},
          {{{1.2262020111083984, -1.4072303771972656}, {1.2149848937988281, -1.3915843963623047}}},
          {{{1.2039527893066406, -1.3761940002441406}, {1.1551876068115234, -1.4111518859863281}}},
          {{{1.1774368286132812, -1.4421882629394531}, {1.2259750366210938, -1.4073925018310547}}},
          {{{1.2259750366210938, -1.4073925018310547}, {1.2262020111083984, -1.4072303771972656}}},
          {{{1.3152103424072266, -1.3311614990234375}, {1.3268089294433594, -1.3473396301269531}}},
          {{{1.3755722045898438, -1.3123817443847656}, {1.3639736175537109, -1.29620361328125}}},
          {{{1.3638553619384766, -1.2960376739501953}, {1.3151664733886719, -1.3309421539306641}}},
          {{{3.2444324493408203, -4.5257282257080078},
            {-0.38001441955566406, 0.53008842468261719}}},
          {{{-0.38001441955566406, 0.53008842468261719},
            {-3.9244308471679688, 5.4742717742919922}}},
          {{{5.2638320922851562, 1.3936328887939453}, {5.2461185455322266, 1.4892196655273438}}},
          {{{5.2461185455322266, 1.4892196655273438}, {5.2361946105957031, 1.5427646636962891}}},
          {{{5.0860404968261719, 1.4351215362548828}, {5.1035976409912109, 1.3403701782226562}}},
          {{{5.1035976409912109, 1.3403701782226562}, {5.1136760711669922, 1.2859878540039062}}},
          {{{1.3757686614990234, 2.3717498779296875}, {2.6108684539794922, 0.64888191223144531}}},
          {{{2.6108684539794922, 0.64888191223144531}, {3.1589221954345703, -0.11561012268066406}}},
          {{{2.7734146118164062, 0.76540946960449219}, {1.5383148193359375, 2.4882774353027344}}},
          {{{3.3214683532714844, 0.0009174346923828125},
            {2.7734146118164062, 0.76540946960449219}}},
          {{{4.6069011688232422, 4.0206375122070312}, {5.1316280364990234, 1.1891231536865234}}},
          {{{5.1316280364990234, 1.1891231536865234}, {5.9689998626708984, -3.3294849395751953}}},
          {{{5.3193206787109375, 1.3236770629882812}, {4.7945938110351562, 4.1551914215087891}}},
          {{{6.1566925048828125, -3.1949310302734375}, {5.3193206787109375, 1.3236770629882812}}}}},
        {{{{5.0369529724121094, 5.3790149688720703},
           {5.0235519409179688, 5.3647041320800781},
           {7.5783233642578125, 2.9723949432373047}},
          {{5.0369529724121094, 5.3790149688720703},
           {7.5783233642578125, 2.9723949432373047},
           {7.5917243957519531, 2.9867057800292969}}},
         {{{{2.0668621063232422, 2.2072238922119141}, {5.3875045776367188, 5.7533721923828125}}},
          {{{5.3875045776367188, 5.7533721923828125}, {9.64288330078125, 10.297735214233398}}},
          {{{8.8336029052734375, 1.8090400695800781}, {8.9108810424804688, 1.8434944152832031}}},
          {{{8.7948780059814453, 1.7917747497558594}, {8.8336029052734375, 1.8090400695800781}}},
          {{{8.7379055023193359, 1.9527816772460938}, {8.6600189208984375, 1.9180564880371094}}},
          {{{8.7760238647460938, 1.9697761535644531}, {8.7379055023193359, 1.9527816772460938}}},
          {{{6.9857921600341797, 3.510040283203125}, {6.9747581481933594, 3.4982585906982422}}},
          {{{6.9934864044189453, 3.5182590484619141}, {6.9857921600341797, 3.510040283203125}}},
          {{{7.4924468994140625, 3.0510292053222656}, {6.9934864044189453, 3.5182590484619141}}},
          {{{7.6650257110595703, 2.8894233703613281}, {7.4924468994140625, 3.0510292053222656}}},
          {{{6.9078559875488281, 3.7194156646728516}, {4.1010074615478516, 0.721954345703125}}},
          {{{4.2469940185546875, 0.5852508544921875}, {7.0538425445556641, 3.5827121734619141}}},
          {{{11.19183349609375, 3.0468273162841797}, {7.9628696441650391, 1.6072425842285156}}},
          {{{7.9628696441650391, 1.6072425842285156}, {3.7237319946289062, -0.28271293640136719}}},
          {{{8.131439208984375, 1.4493923187255859}, {11.360404968261719, 2.88897705078125}}},
          {{{3.892303466796875, -0.44056320190429688}, {8.131439208984375, 1.4493923187255859}}}}},
    };
    for (const Case& c : cases) {
        double ring_area = 0;  // the two triangles: their union is the sliver
        for (const Ring2& r : c.rings)
            ring_area += 0.5 * std::fabs((r[1].x - r[0].x) * (r[2].y - r[0].y) -
                                         (r[2].x - r[0].x) * (r[1].y - r[0].y));
        const RegionTriangles rt =
            mesh_region(c.rings, 0.05, 0.125, 3.3980884896942454e-05, c.contacts);
        ASSERT_FALSE(rt.tri.empty());
        EXPECT_GT(rt.contact_edges, 0u);
        EXPECT_TRUE(rt.refined);  // refined before the contacts went in
        double area = 0;
        for (size_t k = 0; k < rt.tri.size() / 3; ++k) {
            const Vec2 &a = rt.points[size_t(rt.tri[3 * k])],
                       &b = rt.points[size_t(rt.tri[3 * k + 1])],
                       &d = rt.points[size_t(rt.tri[3 * k + 2])];
            const double t = 0.5 * ((b.x - a.x) * (d.y - a.y) - (d.x - a.x) * (b.y - a.y));
            EXPECT_GT(t, 0.0) << "triangle " << k << " is not counter-clockwise";
            EXPECT_LE(t, 0.05 * (1 + 1e-9));
            area += t;
        }
        EXPECT_NEAR(area, ring_area, 1e-9 * ring_area);
    }
}

TEST(Meshing, CoincidentSurfacesOfTwoMaterialsAreMeshedOnce) {
    // A 2 m x 1 m panel and, flush on it and facing the same way, a 1 m x 1 m
    // panel of another material overlapping it by half (a window frame on its
    // wall, a slab's edge on a wall's face): only one surface can be there.
    // The later one keeps the overlap; the earlier one is cut back to the rest.
    Scene s;
    int wall = test::grey(s, "wall", 0.5), frame = test::grey(s, "frame", 0.3);
    s.add_polygon(test::rect_z(0, 0, 2, 1, 0, true, wall));
    s.add_polygon(test::rect_z(1.5, 0, 2.5, 1, 0, true, frame));
    s.add_polygon(
        test::rect_z(0, 0, 2, 1, 0, false, frame));  // the other face of the sheet: not coincident
    MeshingOptions mo;
    mo.max_patch_area = 0.02;
    MeshingStats st;
    PatchMesh m = mesh_scene(s, mo, &st);
    expect_good_mesh(m, st, 0.02, 2.5 + 2.0);
    EXPECT_NEAR(st.covered_area, 0.5, 1e-9);
    double wall_area = 0, frame_up = 0, frame_down = 0;
    for (size_t i = 0; i < m.size(); ++i) {
        if (m.material[i] == wall) {
            wall_area += m.area[i];
            EXPECT_LE(m.centroid[i].x, 1.5) << "wall patch " << i << " under the frame";
        } else {
            (m.normal[i].z > 0 ? frame_up : frame_down) += m.area[i];
        }
    }
    EXPECT_NEAR(wall_area, 1.5, 1e-6);
    EXPECT_NEAR(frame_up, 1.0, 1e-6);
    EXPECT_NEAR(frame_down, 2.0, 1e-6);
}

// Regions that meet at an edge (the faces of a closed icosphere, each its own
// plane) share its ends bit for bit: each region is meshed in its own 2D frame
// on a snap grid, and vertices that differ by a grid step leave cracks that
// hemisphere rays leak through (1 in ~10^6 escaped the closed sphere).
TEST(Meshing, RegionsMeetingAtAnEdgeShareItsEndsExactly) {
    PatchMesh mesh = test::closed_icosphere_mesh();
    size_t shared = 0, apart = 0;
    for (size_t i = 0; i < mesh.positions.size(); ++i)
        for (size_t j = i + 1; j < mesh.positions.size(); ++j) {
            const double d = length(Vec3(mesh.positions[i]) - Vec3(mesh.positions[j]));
            if (d == 0)
                ++shared;
            else if (d < 1e-3)
                ++apart;
        }
    EXPECT_GT(shared, 0u);
    EXPECT_EQ(apart, 0u) << "vertex pairs closer than 1 mm but not equal";
}

// The buildingSMART Duplex apartment (tests/data/duplex-crash/README.md):
// eight faces of a bed in one plane, two stacked quads whose shared edge
// each splits at a different point a micrometre off the straight line. The
// union's outer ring shares two points with a zero-width hole along that
// seam; its simplification dropped them, the hole poked 0.9 µm out through
// the chord, and CGAL's Delaunay refinement on the crossing constraints
// crashed (SIGSEGV in Constrained_triangulation_2::star_hole). Meshed in a
// child process first, so that a crash fails this test, not the binary.
namespace {

// Runs `work` in a child process: success if it finished, failure (with why)
// if it crashed or had not finished after `seconds` (then it is killed).
::testing::AssertionResult finishes_in_a_child(const std::function<void()>& work,
                                               double seconds = 300) {
    pid_t pid = fork();
    if (pid < 0) return ::testing::AssertionFailure() << "fork failed";
    if (pid == 0) {
        work();
        ::_exit(0);
    }
    int status = 0;
    for (double waited = 0;; waited += 0.05) {
        const pid_t got = ::waitpid(pid, &status, WNOHANG);
        if (got == pid) break;
        if (got < 0) return ::testing::AssertionFailure() << "waitpid failed";
        if (waited > seconds) {
            ::kill(pid, SIGKILL);
            ::waitpid(pid, &status, 0);
            return ::testing::AssertionFailure()
                   << "meshing had not finished after " << seconds << " s";
        }
        ::usleep(50000);
    }
    if (WIFSIGNALED(status))
        return ::testing::AssertionFailure() << "meshing killed by signal " << WTERMSIG(status);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        return ::testing::AssertionFailure() << "meshing exited with " << WEXITSTATUS(status);
    return ::testing::AssertionSuccess();
}

::testing::AssertionResult meshes_in_a_child(const std::string& scene, const MeshingOptions& mo,
                                             double seconds = 300) {
    return finishes_in_a_child([&] { mesh_scene(read_scene_file(scene), mo); }, seconds);
}

}  // namespace

TEST(Meshing, DuplexBedSeamMeshesWithoutCrashing) {
    const std::string scene = test::source_path("tests/data/duplex-crash/scene.json");
    ASSERT_TRUE(meshes_in_a_child(scene, MeshingOptions{}));
    Scene s = read_scene_file(scene);
    MeshingStats st;
    PatchMesh m = mesh_scene(s, MeshingOptions{}, &st);
    EXPECT_EQ(st.recovered_regions, 0u);
    EXPECT_EQ(st.fallback_regions, 0u);
    EXPECT_EQ(st.regions, 4u);  // the bed's plane, two slab triangles, the lamp
    EXPECT_NEAR(st.mesh_area, st.region_area, 1e-6 * st.region_area);
    EXPECT_NEAR(st.region_area, st.input_area, 1e-6 * st.input_area);
}

// The Duplex bed seam as the fuzz campaign mutated it (tests/data/duplex-spike/
// README.md): a spike of 1e-12 rad in the bed's plane, on which CGAL's
// Delaunay refinement never returned from a step. The region is meshed
// without refinement, to the patch area, its area whole, and the run says so.
TEST(Meshing, ASpikeTooSharpToRefineIsMeshedUnrefined) {
    const std::string scene = test::source_path("tests/data/duplex-spike/scene.json");
    Scene s = read_scene_file(scene);
    MeshingOptions mo;
    mo.max_patch_area = s.settings.max_patch_area;
    ASSERT_TRUE(meshes_in_a_child(scene, mo, 120));
    MeshingStats st;
    PatchMesh m = mesh_scene(s, mo, &st);
    EXPECT_EQ(st.fallback_regions, 1u);
    for (size_t i = 0; i < m.size(); ++i) ASSERT_LE(m.area[i], mo.max_patch_area * (1 + 1e-6));
    EXPECT_NEAR(st.mesh_area, st.region_area, 1e-6 * st.region_area);
}

// A fuzzed FZK-Haus fragment whose one wall reaches 5 km up (a stray vertex,
// tests/data/stray-vertex/README.md): the wall is meshed unrefined and
// bisected, and no patch may exceed the patch area once its input vertices
// have their exact coordinates back (it was 0.58 m² at 0.25 m²).
TEST(Meshing, AStrayFarVertexMakesNoPatchLargerThanAsked) {
    const std::string scene = test::source_path("tests/data/stray-vertex/scene.json");
    Scene s = read_scene_file(scene);
    MeshingOptions mo;
    mo.max_patch_area = s.settings.max_patch_area;
    ASSERT_TRUE(meshes_in_a_child(scene, mo, 120));
    MeshingStats st;
    PatchMesh m = mesh_scene(s, mo, &st);
    EXPECT_GE(st.fallback_regions, 1u);
    for (size_t i = 0; i < m.size(); ++i)
        ASSERT_LE(m.area[i], mo.max_patch_area * (1 + 1e-9)) << "patch " << i;
}

// A stray vertex 5 km away must not set the building's tolerances: a rug
// 1 cm above a floor of its own material is its own surface (a plane
// tolerance of 1e-5 of the 5 km diagonal, 5 cm, merged it into the floor and
// lost its square metre).
TEST(Meshing, AStrayFarVertexLeavesTheBuildingsTolerancesAlone) {
    Scene s;
    const int grey = test::grey(s, "grey", 0.5);
    for (int i = 0; i < 10; ++i)  // the floor as an export gives it: 100 quads
        for (int j = 0; j < 10; ++j)
            s.add_polygon(
                test::rect_z(0.4 * i, 0.4 * j, 0.4 * (i + 1), 0.4 * (j + 1), 0, true, grey));
    s.add_polygon(test::rect_z(1.5, 1.5, 2.5, 2.5, 0.01, true, grey));
    s.add_polygon({{{0, 0, 5000}, {1, 0, 5000}, {0, 0, 5001}}, grey, "stray"});
    MeshingOptions mo;
    mo.max_patch_area = 0.05;
    MeshingStats st;
    PatchMesh m = mesh_scene(s, mo, &st);
    expect_good_mesh(m, st, 0.05, 16 + 1 + 0.5);
    double rug = 0;
    for (size_t i = 0; i < m.size(); ++i)
        if (m.centroid[i].z > 0.005 && m.centroid[i].z < 1) {
            rug += m.area[i];
            EXPECT_NEAR(m.centroid[i].z, 0.01, 1e-12) << "patch " << i;
        }
    EXPECT_NEAR(rug, 1.0, 1e-6);
}

// The whole Duplex apartment (data/duplex/; meshing about 4 s): no region
// needs CGAL's failure paths, and the patches cover the unions.
TEST(Meshing, DuplexApartmentMeshesWhole) {
    const std::string scene = test::source_path("data/duplex/scene.json");
    MeshingOptions mo;
    mo.max_patch_area = 0.25;
    ASSERT_TRUE(meshes_in_a_child(scene, mo));
    MeshingStats st;
    PatchMesh m = mesh_scene(read_scene_file(scene), mo, &st);
    EXPECT_GT(st.regions, 7000u);
    EXPECT_EQ(st.recovered_regions, 0u);
    EXPECT_EQ(st.dropped_area, 0.0);
    for (size_t i = 0; i < m.size(); ++i) ASSERT_LE(m.area[i], 0.25 * (1 + 1e-9)) << "patch " << i;
    EXPECT_NEAR(st.mesh_area, st.region_area, 1e-6 * st.region_area);
}

// Simplification may not carry one ring across another: here the outer
// ring's bottom bulges 2 µm out at x = 0.5 (below the 10 µm simplification
// tolerance) and a hole reaches 1 µm into the bulge. Dropping the bulge's
// vertex would leave the hole's apex outside the outer ring.
TEST(Meshing, SimplificationKeepsHolesInside) {
    const std::vector<Ring2> polygons{{{0, 0}, {0.5, -2e-6}, {1, 0}, {1, 1}, {0, 1}}};
    const std::vector<Ring2> covered{{{0.5, -1e-6}, {0.6, 0.5}, {0.4, 0.5}}};
    RegionTriangles rt = mesh_region(polygons, 0.05, 0.125, 1e-5, {}, covered);
    EXPECT_TRUE(rt.failure.empty()) << rt.failure;
    EXPECT_TRUE(rt.refined);
    ASSERT_EQ(rt.boundary.size(), 2u);
    const std::vector<Ring2> outer{rt.boundary[0]};
    for (const Vec2& p : rt.boundary[1]) {
        const bool on_or_in = inside_rings(outer, p);
        EXPECT_TRUE(on_or_in) << "hole vertex (" << p.x << ", " << p.y
                              << ") outside the outer ring";
    }
    double area = 0;
    for (size_t k = 0; k < rt.tri.size(); k += 3) {
        const Vec2 &a = rt.points[rt.tri[k]], &b = rt.points[rt.tri[k + 1]],
                   &c = rt.points[rt.tri[k + 2]];
        area += 0.5 * ((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
    }
    EXPECT_NEAR(area, rt.union_area, 1e-9);
    EXPECT_NEAR(rt.union_area, 1 + 1e-6 - 0.5 * 0.2 * (0.5 + 1e-6), 1e-12);
}

// Rings can cross without any simplification: the unit square less a
// triangle over its bottom edge (whose side meets y = 0 at x ≈ 5/14, rounded
// to a double 1.8e-17 to the left) and less a hole whose corner is a double
// 4.4e-17 above y = 0, just inside that side in exact arithmetic and just
// outside it once x = 5/14 is rounded. (Found by a search over doubles.)
// CGAL's refinement on these rings segfaulted; they are triangulated without
// refinement instead, and the region is reported.
TEST(Meshing, RingsThatCrossAfterRoundingAreNotRefined) {
    const std::vector<Ring2> square{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}};
    const std::vector<Ring2> covered{{{0.1, -0.3}, {0.7, 0.4}, {1.5, -0.3}},
                                     {{0.35714285714285715, 4.423544863740858e-17},
                                      {0.15714285714285715, 0.3},
                                      {0.05714285714285715, 0.1}}};
    ASSERT_TRUE(finishes_in_a_child([&] { mesh_region(square, 0.05, 0.125, 1e-5, {}, covered); }));
    RegionTriangles rt = mesh_region(square, 0.05, 0.125, 1e-5, {}, covered);
    EXPECT_NE(rt.failure.find("cross"), std::string::npos) << rt.failure;
    EXPECT_FALSE(rt.refined);
    ASSERT_EQ(rt.boundary.size(), 2u);
    double area = 0;
    for (size_t k = 0; k < rt.tri.size(); k += 3) {
        const Vec2 &a = rt.points[rt.tri[k]], &b = rt.points[rt.tri[k + 1]],
                   &c = rt.points[rt.tri[k + 2]];
        area += 0.5 * ((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
    }
    EXPECT_NEAR(area, rt.union_area, 1e-12);
}

// A ring thinner than the simplification tolerance (a zero-width seam, a
// sliver 1 µm high beside a square) is no surface to light: it goes, and
// its area is reported as dropped.
TEST(Meshing, SliversThinnerThanTheToleranceAreDroppedAndReported) {
    const std::vector<Ring2> polygons{{{0, 0}, {1, 0}, {1, 1}, {0, 1}},
                                      {{2, 0}, {2.1, 0}, {2.05, 1e-6}}};
    RegionTriangles rt = mesh_region(polygons, 0.05, 0.125, 1e-5);
    EXPECT_TRUE(rt.failure.empty()) << rt.failure;
    EXPECT_EQ(rt.boundary.size(), 1u);
    EXPECT_NEAR(rt.dropped_area, 0.5 * 0.1 * 1e-6, 1e-15);
    EXPECT_NEAR(rt.union_area, 1.0, 1e-12);
    for (const Vec2& p : rt.points) EXPECT_LE(p.x, 1.0);
}

// An allocation that fails is a limit (exit status 3), never a geometric
// failure: meshing must not swallow std::bad_alloc and carry on with less.
// The hook below makes the n-th allocation after it is armed fail; the test
// arms it at every point of meshing a small scene (a union, a cover, contact
// edges, refinement) and requires that each failure reaches the caller.
namespace {
std::atomic<long> fail_in{-1};  // allocations until the one that fails; negative: none
std::atomic<long> allocations{0};
std::atomic<bool> failed{false};
}  // namespace

void* operator new(std::size_t n) {
    allocations.fetch_add(1, std::memory_order_relaxed);
    if (fail_in.load(std::memory_order_relaxed) >= 0 && fail_in.fetch_sub(1) == 0) {
        failed = true;
        throw std::bad_alloc();
    }
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
// (GCC warns of free() on memory from new, not seeing that this new is malloc.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

TEST(MeshingFailures, AFailedAllocationIsNeverSwallowed) {
    Scene s;
    int floor = test::grey(s, "floor", 0.5), rug = test::grey(s, "rug", 0.3),
        block = test::grey(s, "block", 0.6);
    s.add_polygon(test::rect_z(0, 0, 2, 1, 0, true, floor));
    s.add_polygon(test::rect_z(1, 0, 3, 1, 0, true, floor));    // overlaps the first: a union
    s.add_polygon(test::rect_z(2.5, 0, 3.5, 1, 0, true, rug));  // coincident: a cover
    test::add_block_sides(s, test::turned_square(1, 0.5, 0, 0.2, 0.3), 0, 0.5,
                          block);  // contact edges
    MeshingOptions mo;
    mo.max_patch_area = 0.02;
    MeshingStats st;
    mesh_scene(s, mo);  // CGAL's first call allocates once-only state
    const long before = allocations;
    const size_t patches = mesh_scene(s, mo, &st).size();
    const long total = allocations - before;
    ASSERT_GT(st.contact_edges, 0u);
    ASSERT_GT(st.covered_area, 0.0);
    ASSERT_GT(total, 1000);
    size_t thrown = 0, trials = 0;
    for (long n = 0; n < total; n += total / 500 + 1, ++trials) {
        failed = false;
        fail_in = n;
        bool threw = false;
        size_t got = 0;
        try {
            got = mesh_scene(s, mo).size();
        } catch (const std::bad_alloc&) {
            threw = true;
        }
        fail_in = -1;
        ASSERT_TRUE(failed) << "allocation " << n << " of " << total << " was not reached";
        EXPECT_TRUE(threw) << "allocation " << n << " of " << total
                           << " failed, and meshing returned " << got << " patches (" << patches
                           << " without the failure)";
        thrown += threw;
    }
    EXPECT_EQ(thrown, trials);
}

// A notch of 2e-5 m in a 1 m edge (a CI fuzz finding, fuzz_export): thinner
// than the boundary's simplification at this patch size, so the boundary is
// meshed straight. The region's area is that of what was meshed, not of the
// notched ring: they differed by 1e-5 m² (1e-5 of the area) before.
TEST(Meshing, TheRegionsAreaIsWhatItsSimplifiedBoundaryEncloses) {
    Scene s = read_scene_text(R"({"radsim": 1, "materials": {"w": {"reflectance": 0.5}},
        "surfaces": [{"polygon": [[0, 0, 0], [0.5, 0.00002, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]],
                      "material": "w"}]})",
                              "notch.json");
    MeshingOptions mo;
    mo.max_patch_area = 0.05;
    MeshingStats st;
    const PatchMesh m = mesh_scene(s, mo, &st);
    expect_good_mesh(m, st, mo.max_patch_area, 1.0);  // the notch meshed straight
    EXPECT_NEAR(st.mesh_area, st.region_area, 1e-9);
    EXPECT_NEAR(st.input_area, 1.0 - 0.5 * 0.00002, 1e-12);
}
