// Closed convex rooms (solvers/geometry/closed_rooms.h): which sets of
// surfaces are found to close a convex room, which patches lie in one and face
// into it, and that nothing in such a room sees past its box (every segment
// to a point outside is blocked, by Embree).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "meshing/mesher.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/lights/direct_light.h"
#include "test_util.h"

using namespace radsim;
using test::grey;
using test::rect_z;

namespace {

InputPolygon quad(Vec3 a, Vec3 b, Vec3 c, Vec3 d, int material) {
    InputPolygon p;
    p.vertices = {a, b, c, d};
    p.material = material;
    p.origin = "test";
    return p;
}

// Along x, 1 m apart: three closed 2 x 2 x 2 m rooms (their floors, ceilings
// and side walls one region each: coplanar, one material), each with a desk
// (a closed box facing out) and a lamp; a room whose wall has a door; a room
// with a window of clear glass; an L-shaped closed room.
struct Building {
    Scene s;
    int wall = 0, desk = 0, lamp = 0, glass = 0;
    Building() {
        wall = grey(s, "wall", 0.5);
        desk = grey(s, "desk", 0.4);
        lamp = grey(s, "lamp", 0.0, 10.0);
        Material g;
        g.name = "glass";
        g.reflectance = Rgb(0.08);
        g.transmittance = Rgb(0.8);
        glass = s.add_material(g);
        for (int k = 0; k < 3; ++k) {
            const double x = 3.0 * k;
            s.add_box({x, 0, 0}, {x + 2, 2, 2}, wall, true, "room");
            s.add_box({x + 0.5, 0.5, 0}, {x + 1.2, 1.0, 0.7}, desk, false, "desk");
            s.add_polygon(rect_z(x + 0.9, 0.9, x + 1.1, 1.1, 1.99, false, lamp));
        }
        // x in [9, 11]: the wall at x = 11 has a door from y = 0.8 to 1.2.
        auto inward_box_but = [&](double x0, bool skip_far_wall) {
            s.add_polygon(rect_z(x0, 0, x0 + 2, 2, 0, true, wall));
            s.add_polygon(rect_z(x0, 0, x0 + 2, 2, 2, false, wall));
            s.add_polygon(quad({x0, 0, 0}, {x0 + 2, 0, 0}, {x0 + 2, 0, 2}, {x0, 0, 2}, wall));
            s.add_polygon(quad({x0 + 2, 2, 0}, {x0, 2, 0}, {x0, 2, 2}, {x0 + 2, 2, 2}, wall));
            s.add_polygon(quad({x0, 2, 0}, {x0, 0, 0}, {x0, 0, 2}, {x0, 2, 2}, wall));
            if (!skip_far_wall)
                s.add_polygon(
                    quad({x0 + 2, 0, 0}, {x0 + 2, 2, 0}, {x0 + 2, 2, 2}, {x0 + 2, 0, 2}, wall));
        };
        inward_box_but(9, true);
        const double xd = 11;
        s.add_polygon(quad({xd, 0, 0}, {xd, 0.8, 0}, {xd, 0.8, 2}, {xd, 0, 2}, wall));
        s.add_polygon(quad({xd, 1.2, 0}, {xd, 2, 0}, {xd, 2, 2}, {xd, 1.2, 2}, wall));
        s.add_polygon(quad({xd, 0.8, 1.8}, {xd, 1.2, 1.8}, {xd, 1.2, 2}, {xd, 0.8, 2}, wall));
        // x in [12, 14]: the wall at x = 14 is glass.
        inward_box_but(12, true);
        s.add_polygon(quad({14, 0, 0}, {14, 2, 0}, {14, 2, 2}, {14, 0, 2}, glass));
        // x in [15, 17], y in [0, 2]: an L (the square x > 16, y > 1 left out).
        const double x0 = 15;
        InputPolygon fl, ce;
        fl.vertices = {{x0, 0, 0},     {x0 + 2, 0, 0}, {x0 + 2, 1, 0},
                       {x0 + 1, 1, 0}, {x0 + 1, 2, 0}, {x0, 2, 0}};
        fl.material = wall;
        fl.origin = "L";
        ce = fl;
        for (Vec3& v : ce.vertices) v.z = 2;
        std::reverse(ce.vertices.begin(), ce.vertices.end());
        s.add_polygon(fl);
        s.add_polygon(ce);
        for (size_t i = 0; i < fl.vertices.size(); ++i) {
            const Vec3 a = fl.vertices[i], b = fl.vertices[(i + 1) % fl.vertices.size()];
            s.add_polygon(quad(a, b, b + Vec3(0, 0, 2), a + Vec3(0, 0, 2), wall));
        }
    }
    // Every length times `scale` (the patches' area target with it).
    PatchMesh mesh(double scale = 1) const {
        Scene scaled = s;
        for (InputPolygon& poly : scaled.polygons)
            for (Vec3& v : poly.vertices) v = v * scale;
        MeshingOptions mo;
        mo.max_patch_area = 0.25 * scale * scale;
        return mesh_scene(scaled, mo);
    }
};

}  // namespace

// At any scale: a building of millimetres, of metres and of kilometres.
TEST(ClosedRooms, FindsTheClosedConvexRoomsAndWhatFacesIntoThem) {
    for (const double scale : {1e-3, 1.0, 1e3}) {
        const Building b;
        const PatchMesh m = b.mesh(scale);
        const SceneGeometry geo(m);
        const ClosedRooms& rooms = geo.rooms();
        EXPECT_EQ(rooms.size(), 6u) << scale;  // three rooms and their desks
        std::vector<int> room_of_x(3, -1);
        int under_desks = 0;
        for (size_t p = 0; p < m.size(); ++p) {
            const Vec3 c = m.centroid[p] / scale;
            const int room = rooms.room_of(p);
            if (c.x > 8.9) {  // the door, the glass, the L
                EXPECT_EQ(room, -1) << "patch " << p << " at x " << c.x;
                continue;
            }
            const int k = int(c.x / 3);
            const bool desk_bottom = m.material[p] == b.desk && m.normal[p].z < -0.5;
            if (desk_bottom) {  // faces into the floor
                EXPECT_EQ(room, -1);
                continue;
            }
            ASSERT_GE(room, 0) << "patch " << p << " at " << c.x << " " << c.y << " " << c.z;
            Box3 box = rooms.box(room);
            box.lo = box.lo / scale;
            box.hi = box.hi / scale;
            const double dx = c.x - 3.0 * k;
            if (c.z < 1e-6 && dx > 0.5 && dx < 1.2 && c.y > 0.5 && c.y < 1.0) {
                // The floor under a desk faces into the desk, and is shut in it.
                EXPECT_NEAR(box.hi.z, 0.7, 1e-3);
                ++under_desks;
                continue;
            }
            // The room's, not the desk's (the desk's faces face out of it).
            EXPECT_NEAR(box.lo.x, 3.0 * k, 1e-3);
            EXPECT_NEAR(box.hi.x, 3.0 * k + 2, 1e-3);
            if (room_of_x[size_t(k)] < 0) room_of_x[size_t(k)] = room;
            EXPECT_EQ(room, room_of_x[size_t(k)]);
        }
        EXPECT_GT(under_desks, 0);
        EXPECT_NE(room_of_x[0], room_of_x[1]);
        EXPECT_NE(room_of_x[1], room_of_x[2]);
    }
}

// What the culling rests on: from every patch in a room, every segment to a
// point beyond the room's box (anywhere about the building) is blocked; from
// the room with a door, some are not.
TEST(ClosedRooms, NothingInARoomSeesPastItsBox) {
    const Building b;
    const PatchMesh m = b.mesh();
    const SceneGeometry geo(m);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    std::uniform_int_distribution<size_t> pick(0, m.size() - 1);
    int tested = 0, blocked = 0, through_door = 0;
    for (int trial = 0; trial < 40000; ++trial) {
        const size_t p = pick(rng);
        const int room = geo.rooms().room_of(p);
        const Vec3 x = geo.offset(geo.sample_point(int(p), u(rng), u(rng)), int(p));
        const Vec3 y(-1 + 19 * u(rng), -1 + 4 * u(rng), -1 + 4 * u(rng));
        Box3 yb;
        yb.extend(y);
        const Ray r{x, y - x, 0, 1};
        if (room < 0) {
            if (m.centroid[p].x > 9 && m.centroid[p].x < 11 && y.x > 11 && y.x < 12 &&
                !geo.tracer().occluded(r))
                ++through_door;
            continue;
        }
        if (geo.rooms().box(room).overlaps(yb)) continue;
        ++tested;
        blocked += geo.tracer().occluded(r);
    }
    EXPECT_GT(tested, 10000);
    EXPECT_EQ(blocked, tested);
    EXPECT_GT(through_door, 0);  // the test finds a way out where there is one
}

// A lamp shut in a closed room costs a point outside the room's box no ray:
// its direct light there is 0 (as the rays would find), and inside the room
// it lights as before.
TEST(ClosedRooms, ALampShutInARoomCostsNoRayOutsideIt) {
    const Building b;
    const PatchMesh m = b.mesh();
    const SceneGeometry geo(m);
    const DirectLight lights(geo);
    for (const Vec3 p : {Vec3(2.5, 1, 1), Vec3(5.5, 1, 1), Vec3(8.5, 1, 2.5)})
        for (const Vec3 n : {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 0, -1)}) {
            size_t rays = 0;
            const Rgb E = lights.irradiance(p, n, 1, 64, &rays);
            EXPECT_EQ(E.sum(), 0.0);
            EXPECT_EQ(rays, 0u) << p.x << " facing " << n.x << " " << n.z;
        }
    EXPECT_GT(lights.shafts_blocked(), 0u);
    size_t rays = 0;
    EXPECT_GT(lights.irradiance(Vec3(4.5, 1.5, 0.5), Vec3(0, 0, 1), 1, 64, &rays).sum(), 0.0);
}
