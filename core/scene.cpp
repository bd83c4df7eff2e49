#include "core/scene.h"

#include <cmath>

namespace radsim {

int Scene::add_material(Material m) {
    materials.push_back(std::move(m));
    return int(materials.size()) - 1;
}

int Scene::find_material(const std::string& n) const {
    for (size_t i = 0; i < materials.size(); ++i)
        if (materials[i].name == n) return int(i);
    return -1;
}

void Scene::add_box(const Vec3& lo, const Vec3& hi, int material, bool inward,
                    const std::string& origin) {
    const Vec3 c[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z},
                       {lo.x, hi.y, lo.z}, {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z},
                       {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    // Outward-facing quads (counter-clockwise seen from outside).
    const int q[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                         {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
    static const char* names[6] = {"-z", "+z", "-y", "+y", "+x", "-x"};
    for (int f = 0; f < 6; ++f) {
        InputPolygon p;
        for (int k = 0; k < 4; ++k) p.vertices.push_back(c[q[f][inward ? 3 - k : k]]);
        p.material = material;
        p.origin = origin + " (face " + names[f] + ")";
        polygons.push_back(std::move(p));
    }
}

double polygon_area(const std::vector<Vec3>& v) {
    Vec3 n;
    for (size_t i = 0; i < v.size(); ++i) n += cross(v[i], v[(i + 1) % v.size()]);
    return 0.5 * length(n);
}

Vec3 polygon_normal(const std::vector<Vec3>& v) {
    Vec3 n;
    for (size_t i = 0; i < v.size(); ++i) n += cross(v[i], v[(i + 1) % v.size()]);
    return normalize(n);
}

double Scene::total_area() const {
    double a = 0;
    for (const auto& p : polygons) a += polygon_area(p.vertices);
    return a;
}

void Scene::resolve_emission() {
    std::vector<double> area(materials.size(), 0.0);
    for (const auto& p : polygons)
        if (p.material >= 0) area[p.material] += polygon_area(p.vertices);
    for (size_t m = 0; m < materials.size(); ++m) {
        Material& mat = materials[m];
        if (!mat.flux) continue;
        // A two-sided emitter radiates its flux from both faces.
        double a = area[m] * (mat.two_sided ? 2.0 : 1.0);
        mat.exitance = a > 0 ? *mat.flux / a : Rgb(0.0);
    }
}

}  // namespace radsim
