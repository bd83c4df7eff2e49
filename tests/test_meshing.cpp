// Meshing: patches no larger than asked, well shaped, area preserved, and
// robust on the degenerate input real exports carry.
#include <gtest/gtest.h>

#include <cmath>

#include "core/scene_reader.h"
#include "test_util.h"

using namespace radsim;

namespace {

void expect_good_mesh(const PatchMesh& m, const MeshingStats& st, double max_area, double expected_area) {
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
    s.add_polygon(test::rect_z(0, 0, 1, 1, 0, true, m));            // exact duplicate
    s.add_polygon(test::rect_z(0.5, 0, 1.5, 1, 0, true, m));        // overlaps half
    for (int k = 0; k < 50; ++k) {                                    // slivers along y = 1..1.001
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
        << "input " << st.input_area << " m², regions " << st.region_area << " m², covered " << st.covered_area;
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
            EXPECT_GT(fine.area[i], 0.05 / 16) << "patch " << i << " at " << to_string(fine.centroid[i]);
        }
        if (fine.twin[i] >= 0) {
            EXPECT_EQ(fine.twin[fine.twin[i]], int(i));
            EXPECT_NEAR(fine.area[i], fine.area[fine.twin[i]], 1e-15);
        }
    }
    // The two-sided rectangle was not refined: it keeps its twins one for one.
    size_t twins_before = mesh.size() - mesh.geom_patch.size(), twins_after = fine.size() - fine.geom_patch.size();
    EXPECT_EQ(twins_after, twins_before);
}

TEST(Meshing, NoFloorPatchStraddlesTheFootOfABlock) {
    // A 0.5 m block (sides only, as the Cornell box's blocks) standing on a
    // 2 m floor, turned by 30°: its four bottom edges lie in the floor's plane.
    // Every floor patch must lie wholly under the block or wholly outside it,
    // else its radiosity averages the lit floor and the dark part beneath.
    Scene s;
    int floor = test::grey(s, "floor", 0.5), block = test::grey(s, "block", 0.5);
    s.add_polygon(test::rect_z(0, 0, 2, 2, 0, true, floor));
    const double c = std::cos(M_PI / 6), sn = std::sin(M_PI / 6), h = 0.5;
    Vec3 foot[4];
    for (int k = 0; k < 4; ++k) {
        const double u = (k == 1 || k == 2) ? 0.25 : -0.25, v = (k >= 2) ? 0.25 : -0.25;
        foot[k] = {1 + c * u - sn * v, 1 + sn * u + c * v, 0};
    }
    for (int k = 0; k < 4; ++k) {  // outward side faces, counter-clockwise seen from outside
        const Vec3 a = foot[k], b = foot[(k + 1) % 4];
        InputPolygon p;
        p.vertices = {a, b, b + Vec3(0, 0, h), a + Vec3(0, 0, h)};
        p.material = block;
        p.origin = "block side";
        s.add_polygon(p);
    }
    MeshingOptions mo;
    mo.max_patch_area = 0.02;
    MeshingStats st;
    PatchMesh m = mesh_scene(s, mo, &st);
    EXPECT_EQ(st.contact_edges, 4u);
    auto under = [&](const Vec3& p) {  // > 0 inside the footprint: the smallest edge cross product
        double sign = 0;
        for (int k = 0; k < 4; ++k) {
            const Vec3 e = foot[(k + 1) % 4] - foot[k], d = p - foot[k];
            sign = std::min(sign == 0 ? 1e300 : sign, e.x * d.y - e.y * d.x);
        }
        return sign;
    };
    int inside = 0, outside = 0;
    for (size_t i = 0; i < m.size(); ++i) {
        if (m.material[i] != floor) continue;
        const double centre = under(m.centroid[i]);
        (centre > 0 ? inside : outside)++;
        for (int k = 0; k < 3; ++k) {
            const double v = under(m.vertex(uint32_t(i), k));
            // Within the snapping grid (1e-7 of the scene) of the block's foot; 1e-6 m² of cross product is 2 µm.
            if (centre > 0) EXPECT_GE(v, -1e-6) << "patch " << i << " under the block reaches outside";
            else EXPECT_LE(v, 1e-6) << "patch " << i << " outside reaches under the block";
        }
    }
    EXPECT_GT(inside, 0);
    EXPECT_GT(outside, 0);
    expect_good_mesh(m, st, 0.02, 4 + 4 * 0.5 * 0.5);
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
    s.add_polygon(test::rect_z(0, 0, 2, 1, 0, false, frame));  // the other face of the sheet: not coincident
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
