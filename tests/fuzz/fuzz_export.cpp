// libFuzzer harness: the CGAL-backed stages (orientation repair, region
// meshing) on fragments of real building exports. The seeds are pieces of the
// bundled Duplex and FZK-Haus (tests/fuzz/make_export_seeds.py) written as
// raw doubles, so that the fuzzer's byte mutations move vertices by anything
// from 1e-13 m (the low mantissa bits: near-coincident vertices, slivers, the
// micrometre gaps of the Duplex crash) to metres, and its cross-overs lay
// one fragment over another (coincident and crossing surfaces).
//
// Bytes: a flags byte (bit 0: repair orientation first; bit 1: two-sided
// material; bits 2-3: patch area 0.05, 0.25, 1 or 4 m^2), then faces, each a
// byte n - 3 (n in 3..8) and n x 3 little-endian doubles. Faces become OBJ
// text for the OBJ reader (so only what a user's file could give is meshed).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "core/error.h"
#include "core/obj_reader.h"
#include "meshing/mesher.h"
#include "meshing/orientation_repair.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 2) return 0;
    const uint8_t flags = data[0];
    std::string obj;
    char line[128];
    int vertices = 0, faces = 0;
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (size_t i = 1; i < size && faces < 300;) {
        const int n = 3 + data[i] % 6;
        ++i;
        if (i + size_t(n) * 24 > size) break;
        std::string f = "f";
        for (int k = 0; k < n; ++k, i += 24) {
            double c[3];
            std::memcpy(c, data + i, 24);
            for (int a = 0; a < 3; ++a) {
                if (!std::isfinite(c[a]) || std::fabs(c[a]) > 1e4) return 0;  // not a building
                lo[a] = std::fmin(lo[a], c[a]);
                hi[a] = std::fmax(hi[a], c[a]);
            }
            std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", c[0], c[1], c[2]);
            obj += line;
            f += " " + std::to_string(++vertices);
        }
        obj += f + "\n";
        ++faces;
    }
    if (faces == 0) return 0;
    radsim::Scene scene;
    radsim::Material m;
    m.name = "export";
    m.reflectance = radsim::Rgb(0.5);
    m.two_sided = flags & 2;
    radsim::ObjOptions opt;
    opt.default_material = scene.add_material(m);
    try {
        radsim::read_obj_text(obj, "fuzz.obj", opt, scene);
    } catch (const radsim::InputError&) {
        return 0;
    }
    if (scene.polygons.empty()) return 0;
    const double patch_area[4] = {0.05, 0.25, 1.0, 4.0};
    radsim::MeshingOptions mo;
    mo.max_patch_area = patch_area[(flags >> 2) & 3];
    if (scene.total_area() / mo.max_patch_area > 2e4) return 0;  // keep each run short
    if (flags & 1) {
        // A lamp over the fragment, facing down, for the repair's light.
        radsim::Material lamp;
        lamp.name = "lamp";
        lamp.exitance = radsim::Rgb(100.0);
        const int l = scene.add_material(lamp);
        const double cx = (lo[0] + hi[0]) / 2, cy = (lo[1] + hi[1]) / 2, z = hi[2] + 0.5;
        scene.add_polygon({{{cx - 0.2, cy - 0.2, z},
                            {cx - 0.2, cy + 0.2, z},
                            {cx + 0.2, cy + 0.2, z},
                            {cx + 0.2, cy - 0.2, z}},
                           l,
                           "lamp"});
        const size_t before = scene.polygons.size();
        const radsim::OrientationRepair rep = radsim::repair_orientation(scene, 1);
        if (scene.polygons.size() != before || rep.reversed_polygons > before) std::abort();
    }
    radsim::MeshingStats st;
    const radsim::PatchMesh mesh = radsim::mesh_scene(scene, mo, &st);
    for (size_t i = 0; i < mesh.size(); ++i)
        if (!(mesh.area[i] > 0) || !std::isfinite(mesh.area[i]) ||
            mesh.area[i] > mo.max_patch_area * (1 + 1e-6)) {
            std::fprintf(stderr, "fuzz_export: patch %zu of %zu has area %.9g m² (patch area %g)\n",
                         i, mesh.size(), mesh.area[i], mo.max_patch_area);
            std::abort();
        }
    // The mesh keeps the regions' area up to what the mesher's snap grid may
    // move (it gives input vertices their exact coordinates back: up to one
    // grid step each, so perimeter x step per polygon; mesher.cpp).
    double lo3[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi3[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL},
           perimeter = 0;
    for (const auto& p : scene.polygons)
        for (size_t k = 0; k < p.vertices.size(); ++k) {
            const radsim::Vec3& v = p.vertices[k];
            perimeter += radsim::length(p.vertices[(k + 1) % p.vertices.size()] - v);
            const double c[3] = {v.x, v.y, v.z};
            for (int a = 0; a < 3; ++a) {
                lo3[a] = std::fmin(lo3[a], c[a]);
                hi3[a] = std::fmax(hi3[a], c[a]);
            }
        }
    const double diag =
        std::fmax(std::hypot(hi3[0] - lo3[0], hi3[1] - lo3[1], hi3[2] - lo3[2]), 1e-9);
    const double snap = std::exp2(std::floor(std::log2(1e-7 * diag)));
    if (st.fallback_regions == 0 &&
        std::fabs(st.mesh_area - st.region_area) > 1e-6 * st.region_area + 2 * perimeter * snap) {
        std::fprintf(
            stderr,
            "fuzz_export: mesh area %.9g m², regions %.9g m² (perimeter %.6g m, snap %.3g m)\n",
            st.mesh_area, st.region_area, perimeter, snap);
        std::abort();
    }
    return 0;
}
