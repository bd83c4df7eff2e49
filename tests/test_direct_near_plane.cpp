// Direct light beside an emitter, close to its plane (issue "Reliability on
// real models"): shadow rays to the emitter's near edge graze the ceiling the
// lamp is set in, and in single precision Embree reports some of them as hits
// on it. Against exact answers: no such segment is blocked, and with full
// visibility the direct light is Lambert's closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "solvers/geometry/point_polygon.h"
#include "solvers/geometry/visibility.h"
#include "solvers/sensors/sensors.h"
#include "test_util.h"

using namespace radsim;

namespace {

// A room of height z whose ceiling holds a square lamp of side `side` at (x0, y0),
// facing down, or (floating) the lamp at z in a room 0.55 m taller. A block on
// the floor makes the room non-convex, so shadow rays are cast.
struct LampBesideTheCeiling {
    Scene scene;
    PatchMesh mesh;
    std::unique_ptr<SceneGeometry> geo;
    double x0, y0, side, z;
    int lamp_region = -1;
    LampBesideTheCeiling(double z_, bool in_ceiling, double x0_ = 1.5337, double y0_ = 1.2191,
                         double side_ = 0.2)
        : x0(x0_), y0(y0_), side(side_), z(z_) {
        const int wall = test::grey(scene, "wall", 0.5),
                  lamp = test::grey(scene, "lamp", 0.0, 100.0);
        scene.add_box({0, 0, 0}, {4.1, 3.3, in_ceiling ? z : z + 0.55}, wall, true, "room");
        scene.add_box({0.5, 0.5, 0}, {1, 1, 0.5}, wall, false, "block");
        scene.add_polygon(test::rect_z(x0, y0, x0 + side, y0 + side, z, false, lamp));
        MeshingOptions mo;
        mo.max_patch_area = 0.05;  // the lamp: two triangles, its edges exactly the input's
        mesh = mesh_scene(scene, mo);
        geo = std::make_unique<SceneGeometry>(mesh);
        for (size_t e = 0; e < mesh.size(); ++e)
            if (!mesh.exitance[e].is_zero()) lamp_region = mesh.region[e];
    }
    // Lambert's closed form for the whole lamp, times its exitance.
    double exact(const Vec3& p, const Vec3& n) const {
        const Vec3 sq[4] = {
            {x0, y0, z}, {x0, y0 + side, z}, {x0 + side, y0 + side, z}, {x0 + side, y0, z}};
        return 100 * point_to_polygon_factor(p, n, sq, 4);
    }
};

}  // namespace

// The segment from a point below the ceiling's plane to a point of the lamp
// crosses that plane only at its end: nothing blocks it. Points 10, 1 and
// 0.1 mm beside the lamp's edge, 1 and 0.1 mm below its plane, to points 1 um
// to 10 cm inside the edge, ending epsilon() short as the shadow rays do.
// Before the fix Embree's float hits on the ceiling blocked 12 of 3600 at
// z = 2.45 and 33 at z = 3 (those to points 1 um inside the edge).
TEST(DirectNearPlane, GrazingRaysToALampInACeilingAreNotBlocked) {
    for (double z : {2.45, 3.0})
        for (bool in_ceiling : {true, false}) {
            LampBesideTheCeiling room(z, in_ceiling);
            const SceneGeometry& geo = *room.geo;
            int blocked = 0, total = 0;
            for (double dx : {0.01, 0.001, 0.0001})
                for (double dz : {0.001, 0.0001})
                    for (int k = 0; k < 20; ++k) {
                        const Vec3 p{room.x0 - dx, room.y0 + 0.1, z - dz * (1 + 0.01 * k)};
                        for (double s : {1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 0.1})
                            for (double y : {0.01, 0.05, 0.1, 0.11, 0.19}) {
                                const Vec3 d = Vec3(room.x0 + s, room.y0 + y, z) - p;
                                const Ray ray{p, d, 0, 1 - geo.epsilon() / length(d)};
                                ++total;
                                blocked += blocked_short_of(geo, ray, room.lamp_region);
                            }
                    }
            EXPECT_EQ(blocked, 0) << "of " << total << " at z = " << z
                                  << (in_ceiling ? " in a ceiling" : " floating");
        }
}

// Sensors beside the lamp, below its plane (1 mm, 0.1 mm and 1 um), facing
// it, up, along its edge and 45 degrees up and down (the lamp then straddles
// the point's horizon and is clipped to it): every shadow ray is clear, so the
// ratio estimator of the visible fraction is exactly 1 and the reading is the
// closed form to round-off (1e-6 relative; measured 7e-16), with shaft
// culling on and off. Before the fixes, 1 um below the ceiling: facing 45
// degrees down, up to 8.9 times the closed form (the sensor was taken to lie
// on the ceiling, and its closed forms were those of a point epsilon() =
// 12 um off it along its normal); without shaft culling, 10 mm beside the
// lamp, up to 71% low (the ray to a point s inside the lamp's edge passes
// under the ceiling's edge at dz s / (dx + s), below float resolution for s
// up to 24 um, and Embree reported the ceiling).
TEST(DirectNearPlane, SensorsBesideALampMatchTheClosedForm) {
    const Vec3 normals[] = {
        {1, 0, 0}, {0, 0, 1}, {0, 1, 0}, normalize(Vec3(1, 0, 1)), normalize(Vec3(1, 0, -1))};
    for (double z : {2.45, 3.0})
        for (bool in_ceiling : {true, false}) {
            LampBesideTheCeiling room(z, in_ceiling);
            SensorSet set;
            set.name = "beside";
            std::vector<double> exact;
            for (double dx : {0.01, 0.001, 0.0001})
                for (double dz : {1e-3, 1e-4, 1e-6})
                    for (const Vec3& n : normals)
                        for (int k = 0; k < 4; ++k) {
                            const Vec3 p{room.x0 - dx, room.y0 + room.side * (0.1 + 0.25 * k),
                                         room.z - dz * (1 + 0.003 * k)};
                            set.points.push_back({p, n});
                            exact.push_back(room.exact(p, n));
                        }
            for (bool shafts : {true, false}) {
                SensorOptions so;
                so.shaft_culling = shafts;
                const auto r = compute_sensors(*room.geo, {set}, {}, so);
                for (size_t k = 0; k < exact.size(); ++k) {
                    ASSERT_GT(exact[k], 0.0);
                    EXPECT_NEAR(r[0][k].direct.g, exact[k], 1e-6 * exact[k])
                        << "at " << set.points[k].position.x << " " << set.points[k].position.y
                        << " " << set.points[k].position.z
                        << (in_ceiling ? " in a ceiling" : " floating") << ", shafts " << shafts;
                }
            }
        }
}
