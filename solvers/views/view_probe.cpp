#include "solvers/views/view_probe.h"

#include <algorithm>

#include "core/camera.h"

namespace radsim {

ViewProbe probe_view(const SceneGeometry& geo, const Camera& cam, int nx, int ny) {
    const CameraFrame f = make_camera_frame(cam);
    std::vector<Ray> rays;
    rays.reserve(size_t(nx) * size_t(ny));
    for (int y = 0; y < ny; ++y)
        for (int x = 0; x < nx; ++x)
            rays.push_back(camera_ray(f, (x + 0.5) * f.width / nx, (y + 0.5) * f.height / ny));
    std::vector<Hit> hits(rays.size());
    geo.tracer().intersect_batch(rays.data(), rays.size(), hits.data(), true);
    ViewProbe p;
    p.rays = int(rays.size());
    const PatchMesh& m = geo.mesh();
    std::vector<int> per_material;
    for (size_t k = 0; k < rays.size(); ++k) {
        const int j = geo.classify(rays[k], hits[k]);
        if (j == SceneGeometry::kMiss) {
            ++p.miss;
        } else if (j == SceneGeometry::kBack) {
            ++p.back;
            const size_t mat = size_t(m.material[m.geom_patch[size_t(hits[k].prim)]]);
            if (mat >= per_material.size()) per_material.resize(mat + 1, 0);
            ++per_material[mat];
        } else {
            ++p.front;
        }
    }
    for (size_t mat = 0; mat < per_material.size(); ++mat)
        if (per_material[mat] > 0) p.back_materials.emplace_back(int(mat), per_material[mat]);
    std::sort(p.back_materials.begin(), p.back_materials.end(),
              [](const auto& a, const auto& b) { return a.second > b.second; });
    return p;
}

}  // namespace radsim
