#include "core/scene.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>

#include "core/photometry.h"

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

namespace {

// Connected pieces of the polygons of material m (sharing a vertex exactly):
// the separate emitters a shared flux is split among.
size_t separate_pieces(const std::vector<InputPolygon>& polygons, int m) {
    std::vector<size_t> parent;
    std::map<std::tuple<double, double, double>, size_t> first;  // vertex -> polygon
    auto find = [&](size_t a) {
        while (parent[a] != a) a = parent[a] = parent[parent[a]];
        return a;
    };
    for (const InputPolygon& p : polygons) {
        if (p.material != m) continue;
        const size_t me = parent.size();
        parent.push_back(me);
        for (const Vec3& v : p.vertices) {
            auto [it, fresh] = first.emplace(std::make_tuple(v.x, v.y, v.z), me);
            if (!fresh) parent[find(me)] = find(it->second);
        }
    }
    size_t roots = 0;
    for (size_t k = 0; k < parent.size(); ++k) roots += find(k) == k;
    return roots;
}

}  // namespace

void Scene::resolve_emission() {
    // Per-surface flux: every surface after the first of such a material
    // gets a copy of it, "name#2", "name#3", ..., with the whole flux.
    const size_t given = materials.size();
    for (size_t m = 0; m < given; ++m) {
        if (!materials[m].flux || !materials[m].per_surface) continue;
        std::map<std::string, int> of_surface;
        for (InputPolygon& p : polygons) {
            if (p.material != int(m)) continue;
            const std::string& key = p.surface.empty() ? p.origin : p.surface;
            auto [it, fresh] = of_surface.emplace(key, int(m));
            if (fresh && of_surface.size() > 1) {
                Material copy = materials[m];
                copy.name += "#" + std::to_string(of_surface.size());
                it->second = add_material(std::move(copy));
            }
            p.material = it->second;
        }
    }
    // A flux shared by separate pieces is split among them by area: say so,
    // since six panels of one material given 18 W each emit 3 W.
    for (size_t m = 0; m < given; ++m) {
        const Material& mat = materials[m];
        if (!mat.flux || mat.per_surface || mat.flux->is_zero()) continue;
        const size_t pieces = separate_pieces(polygons, int(m));
        if (pieces < 2) continue;
        char buf[96];
        std::snprintf(buf, sizeof buf, "%.4g W (%.4g lm)", mat.flux->sum() / 3,
                      to_photometric(*mat.flux));
        warnings.push_back(source + ": materials." + mat.name + ": its flux of " + buf +
                           " is shared by " + std::to_string(pieces) +
                           " separate surfaces, in proportion to their areas; if each should "
                           "emit it, give \"per_surface\": true in its emission");
    }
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

bool Scene::diffusing() const {
    for (const Material& m : materials)
        if (m.diffuses()) return true;
    return false;
}

bool Scene::glazed() const {
    for (const Material& m : materials)
        if (m.transmits()) return true;
    return false;
}

}  // namespace radsim
