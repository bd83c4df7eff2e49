// Stage 1 of the form factors (form_factor_stages.h): the direct light's
// entries G_re by the closed-form point-to-polygon factor with visibility.
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/progress.h"
#include "solvers/lights/direct_light.h"
#include "solvers/radiosity/form_factor_stages.h"

namespace radsim::ff_detail {

std::vector<std::vector<Entry>> direct_pass(const SceneGeometry& geo, const FormFactorOptions& opt,
                                            const RowKinds& kinds, FormFactorStats& ff,
                                            std::atomic<size_t>& rays) {
    const PatchMesh& m = geo.mesh();
    const size_t n = m.size();
    std::vector<std::vector<Entry>> acc(n);
    if (!opt.accurate_direct || kinds.emitters.empty()) return acc;
    const DirectLight lights(geo, opt.skip_visibility_if_convex, opt.shaft_culling);
    const int base_points =
        opt.emitter_points > 0 ? opt.emitter_points : auto_emitter_points(kinds.emitters.size());
    ff.emitter_points = base_points;
    progress_begin("direct light", n, "patches");
    tbb::enumerable_thread_specific<DirectLight::Scratch> accs(
        [&] { return lights.make_scratch(); });
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, n, 8), [&](const tbb::blocked_range<size_t>& range) {
            DirectLight::Scratch& a = accs.local();
            size_t local_rays = 0;
            for (size_t r = range.begin(); r != range.end(); ++r) {
                if (stop_signal()) continue;
                if (kinds.emitter[r]) {  // no direct entries of its own: done
                    progress_add();
                    continue;
                }
                // Receivers within a few of their own sizes of an emitter get 4x the
                // points; where every emitter is far (the factor barely varies across
                // the receiver) a quarter suffices.
                int points = base_points;
                double near = lights.nearest_distance(m.centroid[r]), size = std::sqrt(m.area[r]);
                if (near < 2 * size)
                    points *= 4;
                else if (near > 10 * size)
                    points = std::max(4, points / 4);
                // In a partial shadow, one shadow ray per emitter patch at each of
                // 4x as many points as the 16-point base had (at least 16), not
                // visibility_rays at fewer: the shadow edge across the receiver
                // is what needs the points (test AccurateKernelUnderATableEdge).
                const int vis_points = std::max(16, 4 * points * 16 / base_points);
                const int vis_rays = std::max(1, opt.visibility_rays / 4);
                lights.patch_factors(int(r), points, opt.seed, vis_rays, a, &local_rays,
                                     vis_points);
                std::sort(a.touched.begin(), a.touched.end());
                for (int e : a.touched) {
                    if (a.sum[e] > 0) acc[r].push_back({e, m.area[r] * a.sum[e] / points});
                    a.sum[e] = 0;
                }
                a.touched.clear();
                progress_add();
            }
            rays += local_rays;
        });
    check_stop();
    ff.shafts_tested = lights.shafts_tested();
    ff.shafts_clear = lights.shafts_clear();
    ff.shafts_blocked = lights.shafts_blocked();
    return acc;
}

}  // namespace radsim::ff_detail
