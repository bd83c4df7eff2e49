#include "solvers/radiosity/form_factors.h"

// The driver of the form factors: the stages of form_factor_stages.h in order.
#include <algorithm>
#include <atomic>
#include <string>

#include "core/check.h"
#include "core/error.h"
#include "solvers/radiosity/form_factor_stages.h"
#include "solvers/radiosity/near_pairs.h"

namespace radsim {

int auto_emitter_points(size_t emitting) {
    int k = 16;
    while (k < 256 && double(2 * k) * double(emitting) <= 8192) k *= 2;
    return k;
}

int default_rays_per_patch(size_t patches) {
    double r = 8e6 / double(std::max<size_t>(patches, 1));
    return int(std::clamp(r, 512.0, 4096.0));
}

double estimate_form_factor_bytes(size_t n, int rays, size_t emitter_patches, bool krylov) {
    const double entries = double(n) * std::min<double>(double(n), rays);
    const double closed = double(n) * double(emitter_patches);  // receiver x emitter patch, at most
    // At the peak of assembly: the hit lists (8 B per entry) and the float matrix
    // with its flags (9 B per nonzero, at most two nonzeros per entry); the
    // closed-form entries' lists (16 B) and nonzeros. BiCGSTAB adds a double
    // copy beside the float matrix (20 B per nonzero).
    double per_entry = krylov ? 40 : 26;
    return entries * per_entry + closed * (16 + 2 * (krylov ? 20 : 9)) + double(n) * 64;
}

namespace ff_detail {

bool RowKinds::is_near(size_t i, int j) const {
    return !near.empty() && std::binary_search(near[i].begin(), near[i].end(), j);
}

RowKinds classify_rows(const SceneGeometry& geo, const FormFactorOptions& opt,
                       FormFactorStats& ff) {
    const PatchMesh& m = geo.mesh();
    const size_t n = m.size();
    RowKinds k;
    k.accurate_direct = opt.accurate_direct;
    k.emitter.assign(n, 0);
    k.skip.assign(n, 0);
    for (size_t i = 0; i < n; ++i) {
        k.emitter[i] = !m.exitance[i].is_zero();
        k.skip[i] = m.reflectance[i].is_zero() && !k.emitter[i];
        ff.skipped_rows += k.skip[i];
        if (k.emitter[i]) k.emitters.push_back(int(i));
    }
    // Near and touching pairs other than the emitter pairs also get the
    // closed-form kernel; their hemisphere hits only count as staying in the scene.
    if (opt.near_pairs) {
        k.near = find_near_pairs(geo, opt.near_reach);
        for (size_t i = 0; i < n; ++i) {
            auto& v = k.near[i];
            v.erase(std::remove_if(v.begin(), v.end(),
                                   [&](int j) {
                                       return k.accurate(i, size_t(j)) ||
                                              (k.skip[i] && k.skip[size_t(j)]);
                                   }),
                    v.end());
        }
    }
    return k;
}

}  // namespace ff_detail

FormFactors compute_form_factors(const SceneGeometry& geo, const FormFactorOptions& opt) {
    using namespace ff_detail;
    const PatchMesh& m = geo.mesh();
    const size_t n = m.size();
    FormFactors ff;
    ff.rays_per_patch = opt.rays_per_patch > 0 ? opt.rays_per_patch : default_rays_per_patch(n);
    const int R = ff.rays_per_patch;
    size_t emitting = 0;
    for (size_t i = 0; i < n; ++i) emitting += !m.exitance[i].is_zero();
    double need = estimate_form_factor_bytes(n, R, emitting);
    if (opt.memory_limit > 0 && need > opt.memory_limit)
        throw LimitError(
            "the form-factor matrix needs about " + std::to_string(int(need / 1e6)) + " MB for " +
            std::to_string(n) + " patches, over the memory limit of " +
            std::to_string(int(opt.memory_limit / 1e6)) +
            " MB: raise --max-patch-area, lower rays_per_patch, or raise --memory-limit");
    ff.escape.assign(n, 0.0);
    ff.back.assign(n, 0.0);
    if (geo.glazed()) ff.through.assign(n, 0.0);
    const RowKinds kinds = classify_rows(geo, opt, ff);
    ff.emitter_patches = kinds.emitters.size();
    ff.visibility_skipped = opt.skip_visibility_if_convex && geo.convex();
    std::atomic<size_t> rays{0};

    std::vector<std::vector<Entry>> entries = direct_pass(geo, opt, kinds, ff, rays);
    HemisphereRows hemi = hemisphere_rows(geo, opt, kinds, R, entries, ff, rays);
    near_pair_entries(geo, opt, kinds, hemi.computed, entries, ff, rays);
    ff.back_start.assign(n + 1, 0);
    for (size_t i = 0; i < n; ++i) {
        for (const Hits& h : hemi.back_rows[i])
            ff.back_hits.push_back({h.col, float(double(h.count) / R)});
        ff.back_start[i + 1] = ff.back_hits.size();
    }
    std::vector<std::vector<Hits>>().swap(hemi.back_rows);

    SpMat G;
    std::vector<uint8_t> closed;
    assemble(m, R, hemi.rows, hemi.computed, entries, G, closed);
    balance_rows(m, opt, kinds, hemi.computed, R, G, closed, ff);
    std::vector<uint8_t>().swap(closed);
    ff.G.swap(G);  // Eigen 3.4's SparseMatrix has no move assignment: a copy would double the peak
    ff.row_sum.assign(n, 0.0);
    for (int i = 0; i < int(n); ++i) {
        double s = 0;
        for (SpMat::InnerIterator it(ff.G, i); it; ++it) s += it.value();
        ff.row_sum[i] = s / m.area[i];
        // Light a patch sends out lands somewhere at most once (row_balance.cpp, bound_rows).
        RADSIM_DCHECK(ff.row_sum[i] >= 0 && ff.row_sum[i] <= ff.kept(i) + 1e-5,
                      "row + back + escape - through of F within [0, 1]");
    }
#if RADSIM_DCHECK_ENABLED
    for (int i = 0; i < int(n); ++i)
        for (SpMat::InnerIterator it(ff.G, i); it; ++it)
            RADSIM_DCHECK(ff.G.coeff(int(it.col()), i) == it.value(),
                          "G symmetric (reciprocity A_i F_ij = A_j F_ji)");
#endif
    ff.rays = rays;
    return ff;
}

}  // namespace radsim
