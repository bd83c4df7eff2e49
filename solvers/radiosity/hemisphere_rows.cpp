// Stage 2 of the form factors (form_factor_stages.h): the chapter's
// hemisphere estimator, F_ij ~ N_ij / N_i from cosine-distributed rays at
// stratified points of patch i.
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.h"
#include "core/progress.h"
#include "core/sampling.h"
#include "solvers/radiosity/form_factor_stages.h"

namespace radsim::ff_detail {

namespace {

// Per-thread scratch: dense hit counters and the list of touched columns.
struct RowScratch {
    std::vector<uint32_t> count;
    std::vector<int> touched;
    std::vector<int> backs;  // patches whose backs the row's rays hit, one entry a ray
    std::vector<Ray> rays;
    std::vector<Hit> hits;
};

// A ray of row i that met patch j (hit h): where j is a pane of clear glass,
// the pane takes the hit (`count`) and lets the ray on with the probability
// of its (grey) transmittance at that angle (Russian roulette, so that the
// counts stay whole; `through` counts the crossings): G_ij then holds
// A_i F_ij τ for the pairs that see each other through it, symmetric as τ is
// the same both ways. Returns what the ray ends on: i itself where a pane
// stopped it (absorbed or reflected there: counted already).
template <class Count>
int through_panes(const SceneGeometry& geo, size_t i, Ray& ray, Hit& hit, int j, Rng& rng,
                  size_t& through, Count&& count) {
    const PatchMesh& m = geo.mesh();
    for (int pane = 0; j >= 0 && m.clear(size_t(j)) && pane < SceneGeometry::kMaxPanes; ++pane) {
        if (size_t(j) != i) count(j);
        const double tau = geo.transmission(j, ray.dir).sum() / 3;
        if (!(rng.uniform() < tau)) return int(i);
        ++through;
        ray = geo.beyond(ray, hit);
        hit = geo.tracer().intersect(ray);
        j = geo.classify(ray, hit);
    }
    return j;
}

}  // namespace

// Hemisphere rays, row by row, in waves outwards from the light: first
//    the emitters and the patches they light directly, then every patch a
//    computed row hits, until no new patch is reached. What no wave reaches
//    (rooms behind closed doors, the outside of a closed house, the inside
//    of walls) receives no light: B = E = 0 there exactly, and its rows
//    are never computed (FormFactorOptions::skip_unlit). Before giving up,
//    each unreached patch probes the scene with a few rays of its own, so
//    that a small patch that sees the lit part but is rarely hit by it
//    still joins; rows are seeded by patch, so the result does not depend
//    on the order of the waves.
HemisphereRows hemisphere_rows(const SceneGeometry& geo, const FormFactorOptions& opt,
                               const RowKinds& kinds, int rays_per_row,
                               const std::vector<std::vector<Entry>>& direct, FormFactorStats& ff,
                               std::atomic<size_t>& rays) {
    const PatchMesh& m = geo.mesh();
    const size_t n = m.size();
    const int R = rays_per_row;
    HemisphereRows out;
    std::vector<std::vector<Hits>>& rows = out.rows;
    rows.resize(n);
    out.back_rows.resize(n);
    std::vector<std::atomic<uint8_t>> reached(n);
    out.computed.assign(n, 0);
    std::vector<uint8_t>& computed = out.computed;
    std::vector<uint8_t> probed(n, 0);
    for (size_t i = 0; i < n; ++i)
        reached[i].store(kinds.emitter[i] || !direct[i].empty() || !opt.skip_unlit ||
                             (!opt.lit.empty() && opt.lit[i]),
                         std::memory_order_relaxed);
    // Light that reaches a pane of diffusing glazing leaves its other face.
    auto reach = [&](int j) {
        reached[j].store(1, std::memory_order_relaxed);
        if (m.diffuses(size_t(j))) reached[m.twin[j]].store(1, std::memory_order_relaxed);
    };
    for (size_t i = 0; i < n; ++i)
        if (m.diffuses(i) && reached[i].load(std::memory_order_relaxed)) reach(int(i));
    tbb::enumerable_thread_specific<RowScratch> scratch([&] {
        RowScratch s;
        s.count.assign(n, 0);
        return s;
    });
    auto compute_row = [&](size_t i, RowScratch& s) {
        Rng rng = stream_rng(stream_key(opt.seed, Stream::HemisphereRow, i));
        uint32_t s1 = rng.next(), s2 = rng.next();
        const Vec3 nrm = m.normal[i];
        for (int k = 0; k < R; ++k) {
            // Stratified point (Sobol 2D) and an independent cosine direction.
            Vec3 p =
                geo.sample_point(int(i), van_der_corput(uint32_t(k), s1), sobol2(uint32_t(k), s2));
            Vec3 d = to_world(sample_cosine_hemisphere(rng.uniform(), rng.uniform()), nrm);
            s.rays[k] = Ray{geo.offset(p, int(i)), d, 0, HUGE_VAL};
        }
        geo.tracer().intersect_batch(s.rays.data(), size_t(R), s.hits.data(), false);
        size_t miss = 0, through = 0;
        for (int k = 0; k < R; ++k) {
            int j = geo.classify(s.rays[k], s.hits[k]);
            if (m.glazed())
                j = through_panes(geo, i, s.rays[k], s.hits[k], j, rng, through, [&](int q) {
                    if (s.count[q]++ == 0) s.touched.push_back(q);
                });
            if (j == SceneGeometry::kMiss) {
                ++miss;
                continue;
            }
            if (j == SceneGeometry::kBack) {
                s.backs.push_back(int(m.geom_patch[s.hits[k].prim]));
                continue;
            }
            if (size_t(j) == i)
                continue;  // cannot happen for planar patches; guard against round-off
            if (s.count[j]++ == 0) s.touched.push_back(j);
        }
        ff.escape[i] = double(miss) / R;
        if (!ff.through.empty()) ff.through[i] = double(through) / R;
        ff.back[i] = double(s.backs.size()) / R;
        if (!s.backs.empty()) {
            std::sort(s.backs.begin(), s.backs.end());
            auto& back_row = out.back_rows[i];
            for (size_t a = 0, b; a < s.backs.size(); a = b) {
                for (b = a; b < s.backs.size() && s.backs[b] == s.backs[a]; ++b) {
                }
                back_row.push_back({s.backs[a], uint32_t(b - a)});
            }
            s.backs.clear();
        }
        std::sort(s.touched.begin(), s.touched.end());
        auto& row = rows[i];
        for (int j : s.touched) {
            if (!kinds.accurate(i, size_t(j)) && !kinds.is_near(i, j))
                row.push_back({j, s.count[j]});
            if (!reached[j].load(std::memory_order_relaxed)) reach(j);
            s.count[j] = 0;
        }
        s.touched.clear();
        rays += size_t(R) + through;
        progress_add();
    };
    // Probe: does any of a few cosine rays of patch i hit the front of a reached patch?
    constexpr int kProbeRays = 16;
    auto probe = [&](size_t i) {
        Rng rng = stream_rng(stream_key(opt.seed, Stream::UnlitProbe, i));
        std::array<Ray, kProbeRays> probe_rays;
        std::array<Hit, kProbeRays> hits;
        for (int k = 0; k < kProbeRays; ++k) {
            Vec3 p = geo.sample_point(int(i), rng.uniform(), rng.uniform());
            Vec3 d = to_world(sample_cosine_hemisphere(rng.uniform(), rng.uniform()), m.normal[i]);
            probe_rays[k] = Ray{geo.offset(p, int(i)), d, 0, HUGE_VAL};
        }
        geo.tracer().intersect_batch(probe_rays.data(), kProbeRays, hits.data(), false);
        rays += kProbeRays;
        for (int k = 0; k < kProbeRays; ++k) {
            int j = geo.classify(probe_rays[k], hits[k]);
            if (j >= 0 && computed[j]) return true;
        }
        return false;
    };
    size_t active = 0;
    for (size_t i = 0; i < n; ++i) active += !kinds.skip[i];
    progress_begin("form factors", active, "patches");
    for (;;) {
        std::vector<int> wave;
        for (size_t i = 0; i < n; ++i)
            if (!kinds.skip[i] && !computed[i] && reached[i].load(std::memory_order_relaxed))
                wave.push_back(int(i));
        if (wave.empty()) {
            // Nothing new: let the patches not yet probed look for the lit part.
            std::vector<int> candidates;
            for (size_t i = 0; i < n; ++i)
                if (!kinds.skip[i] && !computed[i] && !probed[i]) candidates.push_back(int(i));
            std::vector<uint8_t> found(candidates.size(), 0);
            tbb::parallel_for(size_t(0), candidates.size(),
                              [&](size_t k) { found[k] = probe(size_t(candidates[k])); });
            for (size_t k = 0; k < candidates.size(); ++k) {
                probed[candidates[k]] = 1;
                if (found[k]) wave.push_back(candidates[k]);
            }
            if (wave.empty()) break;
        }
        tbb::parallel_for(tbb::blocked_range<size_t>(0, wave.size(), 16),
                          [&](const tbb::blocked_range<size_t>& range) {
                              RowScratch& s = scratch.local();
                              s.rays.resize(R);
                              s.hits.resize(R);
                              for (size_t k = range.begin(); k != range.end(); ++k) {
                                  if (stop_signal()) return;
                                  compute_row(size_t(wave[k]), s);
                              }
                          });
        check_stop();
        for (int i : wave) computed[i] = 1;
    }
    for (size_t i = 0; i < n; ++i) ff.unlit_rows += !kinds.skip[i] && !computed[i];
    // The rows no light reaches are done too: their probes decided them (on
    // the FZK-Haus a fifth of the rows, and the line stopped at 80%).
    progress_add(ff.unlit_rows);
    return out;
}

}  // namespace radsim::ff_detail
