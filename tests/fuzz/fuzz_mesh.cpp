// libFuzzer harness: meshing arbitrary triangles. The bytes are read as
// triples of small integers (so that coincident, collinear and coplanar
// vertices are frequent, as in real exports); every triangle the scene reader
// would accept is meshed, and the mesh must keep the area within its snap tolerance.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "meshing/mesher.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 10) return 0;
    radsim::Scene scene;
    radsim::Material m;
    m.name = "w";
    m.reflectance = radsim::Rgb(0.5);
    m.two_sided = data[0] & 1;
    scene.add_material(m);
    double scale = std::ldexp(1.0, int(data[1] % 24) - 12);  // 2^-12 .. 2^11 m
    for (size_t i = 2; i + 9 <= size && scene.polygons.size() < 200; i += 9) {
        radsim::InputPolygon p;
        for (int k = 0; k < 3; ++k)
            p.vertices.push_back({(int8_t(data[i + 3 * k]) % 8) * scale,
                                  (int8_t(data[i + 3 * k + 1]) % 8) * scale,
                                  (int8_t(data[i + 3 * k + 2]) % 8) * scale * 0.5});
        if (radsim::polygon_area(p.vertices) <= 1e-12 * scale * scale) continue;
        p.material = 0;
        scene.add_polygon(p);
    }
    if (scene.polygons.empty()) return 0;
    radsim::MeshingOptions opt;
    opt.max_patch_area = scale * scale * (1 + data[1] % 7);
    radsim::MeshingStats st;
    radsim::PatchMesh mesh = radsim::mesh_scene(scene, opt, &st);
    for (size_t i = 0; i < mesh.size(); ++i)
        if (!(mesh.area[i] > 0) || !std::isfinite(mesh.area[i]) ||
            mesh.area[i] > opt.max_patch_area * (1 + 1e-6))
            std::abort();
    if (st.fallback_regions == 0 &&
        std::fabs(st.mesh_area - st.region_area) > 1e-6 * st.region_area + 1e-9 * scale * scale)
        std::abort();
    return 0;
}
