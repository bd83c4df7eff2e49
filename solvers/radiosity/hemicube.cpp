#include "solvers/radiosity/hemicube.h"

#include <algorithm>
#include <cmath>

#include "core/photometry.h"

namespace radsim {

double hemicube_top_delta(double a, double b, double d_area) {
    const double s = a * a + b * b + 1;
    return d_area / (kPi * s * s);
}

double hemicube_side_delta(double a, double b, double d_area) {
    const double s = a * a + b * b + 1;
    return b * d_area / (kPi * s * s);
}

HemicubeRow hemicube_row(const SceneGeometry& geo, int patch, int resolution) {
    const PatchMesh& m = geo.mesh();
    const Vec3 n = m.normal[size_t(patch)];
    // A frame on the patch: u, v in its plane.
    const Vec3 helper = std::fabs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    const Vec3 u = normalize(cross(helper, n)), v = cross(n, u);
    const Vec3 origin = geo.offset(m.centroid[size_t(patch)], patch);
    const int r = std::max(resolution, 2) & ~1;  // even: the sides are half as tall
    const double d = 2.0 / r, d_area = d * d;
    std::vector<Ray> rays;
    std::vector<double> weight;
    rays.reserve(size_t(3 * r * r));
    weight.reserve(size_t(3 * r * r));
    auto add = [&](const Vec3& dir, double w) {
        rays.push_back({origin, dir, 0.0, HUGE_VAL});
        weight.push_back(w);
    };
    for (int i = 0; i < r; ++i)
        for (int j = 0; j < r; ++j) {
            const double a = -1 + (i + 0.5) * d, b = -1 + (j + 0.5) * d;
            add(u * a + v * b + n, hemicube_top_delta(a, b, d_area));
        }
    // The four sides: (a, +-1, b) and (+-1, a, b) in (u, v, n), b in (0, 1).
    for (int i = 0; i < r; ++i)
        for (int j = 0; j < r / 2; ++j) {
            const double a = -1 + (i + 0.5) * d, b = (j + 0.5) * d;
            const double w = hemicube_side_delta(a, b, d_area);
            add(u * a + v + n * b, w);
            add(u * a - v + n * b, w);
            add(u + v * a + n * b, w);
            add(-u + v * a + n * b, w);
        }
    std::vector<Hit> hits(rays.size());
    geo.tracer().intersect_batch(rays.data(), rays.size(), hits.data(), true);
    HemicubeRow row;
    row.rays = rays.size();
    std::vector<std::pair<int, double>> seen;
    seen.reserve(rays.size());
    for (size_t k = 0; k < rays.size(); ++k) {
        const int j = geo.classify(rays[k], hits[k]);
        if (j == SceneGeometry::kMiss)
            row.missed += weight[k];
        else if (j == SceneGeometry::kBack)
            row.back += weight[k];
        else
            seen.push_back({j, weight[k]});
    }
    std::sort(seen.begin(), seen.end());
    for (const auto& [j, w] : seen) {
        if (!row.factors.empty() && row.factors.back().first == j)
            row.factors.back().second += w;
        else
            row.factors.push_back({j, w});
    }
    return row;
}

}  // namespace radsim
