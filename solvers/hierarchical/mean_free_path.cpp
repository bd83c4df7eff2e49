#include "solvers/hierarchical/mean_free_path.h"

#include <algorithm>
#include <vector>

#include "core/sampling.h"

namespace radsim {

double mean_free_path(const SceneGeometry& geo, int rays, uint64_t seed) {
    const PatchMesh& m = geo.mesh();
    if (m.size() == 0 || rays <= 0) return 0.0;
    std::vector<double> cdf(m.size());
    double total = 0;
    for (size_t i = 0; i < m.size(); ++i) cdf[i] = total += m.area[i];
    if (!(total > 0)) return 0.0;
    Rng rng = stream_rng(stream_key(seed, Stream::MeanFreePath));
    double sum = 0;
    int hits = 0;
    for (int j = 0; j < rays; ++j) {
        const double u = (j + rng.uniform()) / rays * total;
        const size_t p = size_t(std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
        const uint32_t i = uint32_t(std::min(p, m.size() - 1));
        const double u1 = rng.uniform(), u2 = rng.uniform();
        const Vec3 x = triangle_point(m.vertex(i, 0), m.vertex(i, 1), m.vertex(i, 2), u1, u2);
        const double w1 = rng.uniform(), w2 = rng.uniform();
        const Ray ray{geo.offset(x, int(i)),
                      to_world(sample_cosine_hemisphere(w1, w2), m.normal[i]), 0.0, HUGE_VAL};
        Hit hit;
        if (geo.trace(ray, &hit) == SceneGeometry::kMiss) continue;
        sum += hit.t;
        ++hits;
    }
    return hits > 0 ? sum / hits : 0.0;
}

}  // namespace radsim
