// Scenes built in code for the tests, and small helpers.
#pragma once
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/scene.h"
#include "core/solver_method.h"
#include "meshing/mesher.h"

namespace radsim::test {

// The solver of that name (a test's parameter); fails the test for a name that is none.
inline SolverMethod solver(const std::string& name) {
    SolverMethod m = SolverMethod::Shooting;
    EXPECT_TRUE(parse_solver(name, m)) << name;
    return m;
}

// The lux column (the 12th: set,index,x,y,z,nx,ny,nz,E_r,E_g,E_b,lux,...) of
// a sensors.csv row.
inline double csv_lux(const std::string& row) {
    size_t at = 0;
    for (int comma = 0; comma < 11 && at != std::string::npos; ++comma) at = row.find(',', at) + 1;
    return std::stod(row.substr(at, row.find(',', at) - at));
}

inline std::string source_path(const std::string& rel) {
    return std::string(RADSIM_SOURCE_DIR) + "/" + rel;
}

inline int grey(Scene& s, const std::string& name, double rho, double exitance = 0,
                bool two_sided = false) {
    Material m;
    m.name = name;
    m.reflectance = Rgb(rho);
    m.exitance = Rgb(exitance);
    m.two_sided = two_sided;
    return s.add_material(m);
}

// Skips the current test when something outside the project is missing, but
// fails it when the environment variable `required` is set: scripts/test.sh
// sets RADSIM_REQUIRE_DISPLAY (the suites run under Xvfb) and, once Radiance
// is installed, RADSIM_REQUIRE_RADIANCE, so CI cannot pass by skipping.
#define RADSIM_SKIP_UNLESS_REQUIRED(required, why)                                         \
    do {                                                                                   \
        if (std::getenv(required)) FAIL() << (why) << ", but " << (required) << " is set"; \
        GTEST_SKIP() << (why);                                                             \
    } while (0)

// Howell B-3: factor from a differential area to a parallel rectangle a x b,
// the area below one corner at distance c (A Catalog of Radiation Heat
// Transfer Configuration Factors).
inline double howell_point_corner_rectangle(double a, double b, double c) {
    double A = a / c, B = b / c;
    return 1 / (2 * M_PI) *
           (A / std::sqrt(1 + A * A) * std::atan(B / std::sqrt(1 + A * A)) +
            B / std::sqrt(1 + B * B) * std::atan(A / std::sqrt(1 + B * B)));
}

// Axis-aligned rectangle facing `facing_up` (+z) or down, at height z.
inline InputPolygon rect_z(double x0, double y0, double x1, double y1, double z, bool facing_up,
                           int mat) {
    InputPolygon p;
    if (facing_up)
        p.vertices = {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
    else
        p.vertices = {{x0, y0, z}, {x0, y1, z}, {x1, y1, z}, {x1, y0, z}};
    p.material = mat;
    p.origin = "test";
    return p;
}

// A penumbra with a closed form: a 1 m lamp (grey "lamp", exitance 10) at
// z = 1 facing down, behind a blocker at z = 0.5 (grey 0.5) whose oblique
// edge x = 0.3 + 0.2 y falls, seen from (0.5, 0.5, 0), on the lamp's plane
// along x = 0.2 + 0.2 y, across both of the lamp's triangles when meshed at
// 1 m²: the lit part is oblique_edge_lit(), wound as the lamp. Returns the
// lamp's material.
inline int oblique_edge_scene(Scene& s) {
    const int lamp = grey(s, "lamp", 0.0, 10.0), block = grey(s, "block", 0.5);
    s.add_polygon(rect_z(0, 0, 1, 1, 1, false, lamp));
    InputPolygon b;
    b.vertices = {{-1, -1, 0.5}, {0.1, -1, 0.5}, {0.7, 2, 0.5}, {-1, 2, 0.5}};
    b.material = block;
    b.origin = "test";
    s.add_polygon(b);
    return lamp;
}
inline std::array<Vec3, 4> oblique_edge_lit() {
    return {Vec3{0.2, 0, 1}, Vec3{0.4, 1, 1}, Vec3{1, 1, 1}, Vec3{1, 0, 1}};
}

// Corners of a square of side 2 `half` centred on (cx, cy) at height z,
// turned by `angle` about z, counter-clockwise seen from above.
inline std::array<Vec3, 4> turned_square(double cx, double cy, double z, double half,
                                         double angle) {
    const double c = std::cos(angle), s = std::sin(angle);
    std::array<Vec3, 4> q;
    for (int k = 0; k < 4; ++k) {
        const double u = (k == 1 || k == 2) ? half : -half, v = (k >= 2) ? half : -half;
        q[size_t(k)] = {cx + c * u - s * v, cy + s * u + c * v, z};
    }
    return q;
}

// The four outward sides of a block on the footprint `foot` (as turned_square
// gives it), from height z0 to z1: no bottom, as the Cornell box's blocks.
inline void add_block_sides(Scene& s, const std::array<Vec3, 4>& foot, double z0, double z1,
                            int mat) {
    for (size_t k = 0; k < 4; ++k) {  // counter-clockwise seen from outside
        const Vec3 a{foot[k].x, foot[k].y, 0}, b{foot[(k + 1) % 4].x, foot[(k + 1) % 4].y, 0};
        InputPolygon p;
        p.vertices = {a + Vec3(0, 0, z0), b + Vec3(0, 0, z0), b + Vec3(0, 0, z1),
                      a + Vec3(0, 0, z1)};
        p.material = mat;
        p.origin = "block side";
        s.add_polygon(p);
    }
}

// Icosphere of radius r, faces pointing inward, `levels` subdivisions.
inline std::vector<std::vector<Vec3>> icosphere_inward(double r, int levels) {
    const double t = (1 + std::sqrt(5.0)) / 2;
    std::vector<Vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                           {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                           {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    std::vector<std::array<Vec3, 3>> f;
    const int idx[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                            {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                            {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                            {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    for (auto& i : idx) f.push_back({normalize(v[i[0]]), normalize(v[i[1]]), normalize(v[i[2]])});
    for (int l = 0; l < levels; ++l) {
        std::vector<std::array<Vec3, 3>> g;
        for (auto& tri : f) {
            Vec3 a = normalize(tri[0] + tri[1]), b = normalize(tri[1] + tri[2]),
                 c = normalize(tri[2] + tri[0]);
            g.push_back({tri[0], a, c});
            g.push_back({tri[1], b, a});
            g.push_back({tri[2], c, b});
            g.push_back({a, b, c});
        }
        f.swap(g);
    }
    std::vector<std::vector<Vec3>> out;
    for (auto& tri : f) out.push_back({tri[0] * r, tri[2] * r, tri[1] * r});  // reversed: inward
    return out;
}

// The closed unit icosphere of icosphere_inward(1, 2), one grey material,
// each of its 320 faces one patch.
inline PatchMesh closed_icosphere_mesh() {
    Scene s;
    int m = grey(s, "wall", 0.5);
    for (auto& tri : icosphere_inward(1.0, 2)) s.add_polygon({tri, m, "sphere"});
    MeshingOptions mo;
    mo.max_patch_area = 1.0;
    return mesh_scene(s, mo);
}

}  // namespace radsim::test
