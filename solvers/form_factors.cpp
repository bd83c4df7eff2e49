#include "solvers/form_factors.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/progress.h"
#include "core/sampling.h"
#include "solvers/direct_light.h"
#include "solvers/near_pairs.h"
#include "solvers/point_polygon.h"

namespace radsim {

namespace {

bool emits(const PatchMesh& m, size_t i) { return !m.exitance[i].is_zero(); }

struct Entry {
    int col;
    double val;
};

// One column of a hemisphere row: how many of the row's rays hit patch `col`.
struct Hits {
    int col;
    uint32_t count;
};

// Per-thread scratch: dense hit counters and the list of touched columns.
struct RowScratch {
    std::vector<uint32_t> count;
    std::vector<int> touched;
    std::vector<Ray> rays;
    std::vector<Hit> hits;
};

}  // namespace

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

double visible_fraction(const SceneGeometry& geo, const Vec3& p, const Vec3& n, int e, int rays, uint64_t seed,
                        int ignore_patch) {
    const PatchMesh& m = geo.mesh();
    const Vec3 a = m.vertex(e, 0), b = m.vertex(e, 1), c = m.vertex(e, 2);
    const Vec3 ne = m.normal[e];
    uint32_t scramble = uint32_t(mix64(seed));
    double wsum = 0, vsum = 0;
    for (int k = 0; k < rays; ++k) {
        Vec3 q = triangle_point(a, b, c, van_der_corput(uint32_t(k), scramble), sobol2(uint32_t(k), scramble >> 7));
        Vec3 d = q - p;
        double r2 = length2(d);
        if (!(r2 > 0)) continue;
        double cp = dot(d, n), ce = -dot(d, ne);
        if (cp <= 0 || ce <= 0) continue;
        double w = cp * ce / (r2 * r2);
        wsum += w;
        // The segment from p to just short of the emitter: hits there are the emitter itself.
        double len = std::sqrt(r2);
        Ray ray{p, d, 0, 1 - geo.epsilon() / len};
        if (!blocked_short_of(geo, ray, m.region[e])) vsum += w;
    }
    (void)ignore_patch;
    return wsum > 0 ? vsum / wsum : 1.0;
}

FormFactors compute_form_factors(const SceneGeometry& geo, const FormFactorOptions& opt) {
    const PatchMesh& m = geo.mesh();
    const size_t n = m.size();
    FormFactors ff;
    ff.rays_per_patch = opt.rays_per_patch > 0 ? opt.rays_per_patch : default_rays_per_patch(n);
    const int R = ff.rays_per_patch;
    size_t emitting = 0;
    for (size_t i = 0; i < n; ++i) emitting += emits(m, i);
    double need = estimate_form_factor_bytes(n, R, emitting);
    if (opt.memory_limit > 0 && need > opt.memory_limit)
        throw LimitError("the form-factor matrix needs about " + std::to_string(int(need / 1e6)) + " MB for " +
                         std::to_string(n) + " patches, over the memory limit of " +
                         std::to_string(int(opt.memory_limit / 1e6)) +
                         " MB: raise --max-patch-area, lower rays_per_patch, or raise --memory-limit");
    ff.escape.assign(n, 0.0);
    ff.back.assign(n, 0.0);
    std::vector<uint8_t> skip(n), emitter(n);
    for (size_t i = 0; i < n; ++i) {
        emitter[i] = emits(m, i);
        skip[i] = m.reflectance[i].is_zero() && !emitter[i];
        ff.skipped_rows += skip[i];
    }
    auto accurate = [&](size_t i, size_t j) { return opt.accurate_direct && emitter[i] != emitter[j]; };
    // Near and touching pairs (near_pairs.h) other than the emitter pairs above
    // also get the closed-form kernel; their hemisphere hits only count as
    // staying in the scene.
    std::vector<std::vector<int>> near;
    if (opt.near_pairs) {
        near = find_near_pairs(geo, opt.near_reach);
        for (size_t i = 0; i < n; ++i) {
            auto& v = near[i];
            v.erase(std::remove_if(v.begin(), v.end(),
                                   [&](int j) { return accurate(i, size_t(j)) || (skip[i] && skip[size_t(j)]); }),
                    v.end());
        }
    }
    auto is_near = [&](size_t i, int j) { return !near.empty() && std::binary_search(near[i].begin(), near[i].end(), j); };

    // 1. Accurate kernel for (non-emitter, emitter) pairs: at stratified points
    //    of each receiver, the closed-form factor to every emitter patch times
    //    its visible fraction (direct_light.h); G_re = A_r mean_k F_k V_k.
    std::vector<int> emitters;
    for (size_t i = 0; i < n; ++i)
        if (emitter[i]) emitters.push_back(int(i));
    ff.emitter_patches = emitters.size();
    ff.visibility_skipped = opt.skip_visibility_if_convex && geo.convex();
    std::atomic<size_t> ray_count{0};
    std::vector<std::vector<Entry>> acc(n);
    if (opt.accurate_direct && !emitters.empty()) {
        const DirectLight lights(geo, opt.skip_visibility_if_convex, opt.shaft_culling);
        const int base_points = opt.emitter_points > 0 ? opt.emitter_points : auto_emitter_points(emitters.size());
        ff.emitter_points = base_points;
        progress_begin("direct light", n, "patches");
        tbb::enumerable_thread_specific<DirectLight::Scratch> accs([&] { return lights.make_scratch(); });
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 8), [&](const tbb::blocked_range<size_t>& range) {
            DirectLight::Scratch& a = accs.local();
            size_t local_rays = 0;
            for (size_t r = range.begin(); r != range.end(); ++r) {
                if (emitter[r] || stop_signal()) continue;
                // Receivers within a few of their own sizes of an emitter get 4x the
                // points; where every emitter is far (the factor barely varies across
                // the receiver) a quarter suffices.
                int points = base_points;
                double near = lights.nearest_distance(m.centroid[r]), size = std::sqrt(m.area[r]);
                if (near < 2 * size) points *= 4;
                else if (near > 10 * size) points = std::max(4, points / 4);
                // In a partial shadow, one shadow ray per emitter patch at each of
                // 4x as many points as the 16-point base had (at least 16), not
                // visibility_rays at fewer: the shadow edge across the receiver
                // is what needs the points (a floor patch under a desk's edge, 3%
                // lit, came out 10x too bright from 4 points).
                const int vis_points = std::max(16, 4 * points * 16 / base_points);
                const int vis_rays = std::max(1, opt.visibility_rays / 4);
                lights.patch_factors(int(r), points, opt.seed, vis_rays, a, &local_rays, vis_points);
                std::sort(a.touched.begin(), a.touched.end());
                for (int e : a.touched) {
                    if (a.sum[e] > 0) acc[r].push_back({e, m.area[r] * a.sum[e] / points});
                    a.sum[e] = 0;
                }
                a.touched.clear();
                progress_add();
            }
            ray_count += local_rays;
        });
        check_stop();
        ff.shafts_tested = lights.shafts_tested();
        ff.shafts_clear = lights.shafts_clear();
        ff.shafts_blocked = lights.shafts_blocked();
    }
    // 2. Hemisphere rays, row by row, in waves outwards from the light: first
    //    the emitters and the patches they light directly, then every patch a
    //    computed row hits, until no new patch is reached. What no wave reaches
    //    (rooms behind closed doors, the outside of a closed house, the inside
    //    of walls) receives no light: B = E = 0 there exactly, and its rows
    //    are never computed (FormFactorOptions::skip_unlit). Before giving up,
    //    each unreached patch probes the scene with a few rays of its own, so
    //    that a small patch that sees the lit part but is rarely hit by it
    //    still joins; rows are seeded by patch, so the result does not depend
    //    on the order of the waves.
    std::vector<std::vector<Hits>> rows(n);
    std::vector<std::atomic<uint8_t>> reached(n);
    std::vector<uint8_t> computed(n, 0), probed(n, 0);
    for (size_t i = 0; i < n; ++i)
        reached[i].store(emitter[i] || !acc[i].empty() || !opt.skip_unlit, std::memory_order_relaxed);
    tbb::enumerable_thread_specific<RowScratch> scratch([&] {
        RowScratch s;
        s.count.assign(n, 0);
        return s;
    });
    auto compute_row = [&](size_t i, RowScratch& s) {
        Rng rng(opt.seed, mix64(i + 1));
        uint32_t s1 = rng.next(), s2 = rng.next();
        const Vec3 nrm = m.normal[i];
        for (int k = 0; k < R; ++k) {
            // Stratified point (Sobol 2D) and an independent cosine direction.
            Vec3 p = geo.sample_point(int(i), van_der_corput(uint32_t(k), s1), sobol2(uint32_t(k), s2));
            Vec3 d = to_world(sample_cosine_hemisphere(rng.uniform(), rng.uniform()), nrm);
            s.rays[k] = Ray{geo.offset(p, int(i)), d, 0, HUGE_VAL};
        }
        geo.tracer().intersect_batch(s.rays.data(), size_t(R), s.hits.data(), false);
        size_t miss = 0, backs = 0;
        for (int k = 0; k < R; ++k) {
            int j = geo.classify(s.rays[k], s.hits[k]);
            if (j == SceneGeometry::kMiss) { ++miss; continue; }
            if (j == SceneGeometry::kBack) { ++backs; continue; }
            if (size_t(j) == i) continue;  // cannot happen for planar patches; guard against round-off
            if (s.count[j]++ == 0) s.touched.push_back(j);
        }
        ff.escape[i] = double(miss) / R;
        ff.back[i] = double(backs) / R;
        std::sort(s.touched.begin(), s.touched.end());
        auto& row = rows[i];
        for (int j : s.touched) {
            if (!accurate(i, size_t(j)) && !is_near(i, j)) row.push_back({j, s.count[j]});
            if (!reached[j].load(std::memory_order_relaxed)) reached[j].store(1, std::memory_order_relaxed);
            s.count[j] = 0;
        }
        s.touched.clear();
        ray_count += size_t(R);
        progress_add();
    };
    // Probe: does any of a few cosine rays of patch i hit the front of a reached patch?
    constexpr int kProbeRays = 16;
    auto probe = [&](size_t i) {
        Rng rng(opt.seed ^ 0x5bd1e995u, mix64(i + 1));
        std::array<Ray, kProbeRays> rays;
        std::array<Hit, kProbeRays> hits;
        for (int k = 0; k < kProbeRays; ++k) {
            Vec3 p = geo.sample_point(int(i), rng.uniform(), rng.uniform());
            Vec3 d = to_world(sample_cosine_hemisphere(rng.uniform(), rng.uniform()), m.normal[i]);
            rays[k] = Ray{geo.offset(p, int(i)), d, 0, HUGE_VAL};
        }
        geo.tracer().intersect_batch(rays.data(), kProbeRays, hits.data(), false);
        ray_count += kProbeRays;
        for (int k = 0; k < kProbeRays; ++k) {
            int j = geo.classify(rays[k], hits[k]);
            if (j >= 0 && computed[j]) return true;
        }
        return false;
    };
    size_t active = 0;
    for (size_t i = 0; i < n; ++i) active += !skip[i];
    progress_begin("form factors", active, "patches");
    for (;;) {
        std::vector<int> wave;
        for (size_t i = 0; i < n; ++i)
            if (!skip[i] && !computed[i] && reached[i].load(std::memory_order_relaxed)) wave.push_back(int(i));
        if (wave.empty()) {
            // Nothing new: let the patches not yet probed look for the lit part.
            std::vector<int> candidates;
            for (size_t i = 0; i < n; ++i)
                if (!skip[i] && !computed[i] && !probed[i]) candidates.push_back(int(i));
            std::vector<uint8_t> found(candidates.size(), 0);
            tbb::parallel_for(size_t(0), candidates.size(), [&](size_t k) { found[k] = probe(size_t(candidates[k])); });
            for (size_t k = 0; k < candidates.size(); ++k) {
                probed[candidates[k]] = 1;
                if (found[k]) wave.push_back(candidates[k]);
            }
            if (wave.empty()) break;
        }
        tbb::parallel_for(tbb::blocked_range<size_t>(0, wave.size(), 16), [&](const tbb::blocked_range<size_t>& range) {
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
    for (size_t i = 0; i < n; ++i) ff.unlit_rows += !skip[i] && !computed[i];

    // 2b. The near pairs' factors, once per pair, where both rows take part
    //     (computed, or a black patch that has no row); into acc with i < j.
    if (!near.empty()) {
        std::vector<std::pair<int, int>> pairs;
        auto takes_part = [&](size_t i) { return computed[i] || skip[i]; };
        for (size_t i = 0; i < n; ++i)
            for (int j : near[i])
                if (size_t(j) > i && takes_part(i) && takes_part(size_t(j))) pairs.push_back({int(i), j});
        std::vector<double> value(pairs.size());
        progress_begin("near pairs", pairs.size(), "pairs");
        tbb::parallel_for(tbb::blocked_range<size_t>(0, pairs.size(), 64), [&](const tbb::blocked_range<size_t>& r) {
            size_t local = 0;
            for (size_t k = r.begin(); k != r.end(); ++k) {
                if (stop_signal()) return;
                // One shadow ray per point where the shaft is not clear: the points are stratified.
                value[k] = near_pair_factor(geo, pairs[k].first, pairs[k].second, opt.near_points, 1, opt.seed, &local);
                progress_add();
            }
            ray_count += local;
        });
        check_stop();
        for (size_t k = 0; k < pairs.size(); ++k)
            if (value[k] > 0) acc[size_t(pairs[k].first)].push_back({pairs[k].second, value[k]});
        ff.near_pairs = pairs.size();
    }

    // 3. Assembly straight into compressed rows of floats: no triplets and no
    //    double copy (the peak is the hit lists, 8 bytes per entry, plus the
    //    matrix, 8 per nonzero, plus a flag byte). Symmetrised with
    //    inverse-variance weights: the estimate of G_ij from row i has variance
    //    ~ A_i G_ij / R, so G_ij = (A_j M_ij + A_i M_ji)/(A_i + A_j) with
    //    M_ij = A_i N_ij / R: a small patch's own rays decide its factors. The
    //    closed-form entries (acc) go in too, flagged: balancing leaves them alone.
    using SpMat = Eigen::SparseMatrix<float, Eigen::RowMajor, int>;
    auto weighted = [&](size_t i, const Hits& h) {
        // A column whose own row was not computed has only this estimate.
        double w = !computed[h.col] ? 1.0 : m.area[h.col] / (m.area[i] + m.area[h.col]);
        return w * m.area[i] * double(h.count) / R;
    };
    // Whether row j holds column i too (then the pair is stored once, from i < j).
    auto mirrored = [&](size_t i, int j) {
        const auto& r = rows[size_t(j)];
        return std::binary_search(r.begin(), r.end(), Hits{int(i), 0},
                                  [](const Hits& a, const Hits& b) { return a.col < b.col; });
    };
    std::vector<int64_t> start(n + 1, 0);
    for (size_t i = 0; i < n; ++i) {
        for (const Hits& h : rows[i])
            if (size_t(h.col) > i || !mirrored(i, h.col)) {
                ++start[i + 1];
                ++start[size_t(h.col) + 1];
            }
        for (const Entry& e : acc[i]) {
            ++start[i + 1];
            ++start[size_t(e.col) + 1];
        }
    }
    for (size_t i = 0; i < n; ++i) start[i + 1] += start[i];
    if (start[n] > int64_t(std::numeric_limits<int>::max()))
        throw LimitError("the form-factor matrix has " + std::to_string(start[n]) +
                         " nonzeros, more than a 32-bit index holds: raise --max-patch-area");
    SpMat G(static_cast<int>(n), static_cast<int>(n));
    G.resizeNonZeros(Eigen::Index(start[n]));
    int* outer = G.outerIndexPtr();
    int* inner = G.innerIndexPtr();
    float* value = G.valuePtr();
    std::vector<uint8_t> closed(static_cast<size_t>(start[n]), uint8_t(0));
    {
        std::vector<int64_t> cursor(start.begin(), start.end() - 1);
        auto put = [&](size_t r, int c, float v, uint8_t f) {
            int64_t k = cursor[r]++;
            inner[k] = c;
            value[k] = v;
            closed[size_t(k)] = f;
        };
        for (size_t i = 0; i < n; ++i) {
            for (const Hits& h : rows[i]) {
                double v = weighted(i, h);
                if (size_t(h.col) < i && mirrored(i, h.col)) continue;  // stored from row h.col
                if (size_t(h.col) > i && mirrored(i, h.col)) {
                    const auto& r = rows[size_t(h.col)];
                    auto it = std::lower_bound(r.begin(), r.end(), Hits{int(i), 0},
                                               [](const Hits& a, const Hits& b) { return a.col < b.col; });
                    v += weighted(size_t(h.col), *it);
                }
                put(i, h.col, float(v), 0);
                put(size_t(h.col), int(i), float(v), 0);
            }
            for (const Entry& e : acc[i]) {
                put(i, e.col, float(e.val), 1);
                put(size_t(e.col), int(i), float(e.val), 1);
            }
        }
        for (size_t i = 0; i <= n; ++i) outer[i] = int(start[i]);
    }
    std::vector<std::vector<Hits>>().swap(rows);
    std::vector<std::vector<Entry>>().swap(acc);
    // Columns in order within each row (a closed-form entry never shares a
    // column with a Monte Carlo one: the rows above left those pairs out).
    tbb::parallel_for(size_t(0), n, [&](size_t i) {
        struct E3 {
            int c;
            float v;
            uint8_t f;
        };
        std::vector<E3> row;
        for (int64_t k = start[i]; k < start[i + 1]; ++k) row.push_back({inner[k], value[k], closed[size_t(k)]});
        std::sort(row.begin(), row.end(), [](const E3& a, const E3& b) { return a.c < b.c; });
        for (size_t q = 0; q < row.size(); ++q) {
            int64_t k = start[i] + int64_t(q);
            inner[k] = row[q].c;
            value[k] = row[q].v;
            closed[size_t(k)] = row[q].f;
        }
    });

    // 4. Symmetric Sinkhorn balancing of the Monte Carlo entries (Knight 2008):
    //    find d with d_i sum_j G_ij d_j = t_i, t_i = A_i (1 - escape_i - back_i) - closed-form part.
    auto coeff = [&](size_t r, int c) -> float& {
        int* b = inner + outer[r];
        int* e = inner + outer[r + 1];
        return value[std::lower_bound(b, e, c) - inner];
    };
    std::vector<double> target(n, -1), d(n, 1.0), accsum(n, 0.0);
    auto sum_closed = [&] {
        std::fill(accsum.begin(), accsum.end(), 0.0);
        for (size_t i = 0; i < n; ++i)
            for (int64_t k = outer[i]; k < outer[i + 1]; ++k)
                if (closed[size_t(k)]) accsum[i] += value[k];
    };
    sum_closed();
    // In a closed scene an emitter's row must sum to 1 - back_e; rescale its
    // direct-light entries by what their quadrature missed. Closed means that
    // no ray of any row escaped: one emitter patch whose few rays happened to
    // miss an opening proves nothing (the Cornell box at 16 rays per patch had
    // its direct light rescaled up by 0.5% so).
    bool closed_scene = opt.accurate_direct;
    for (size_t i = 0; i < n && closed_scene; ++i) closed_scene = ff.escape[i] == 0;
    bool rescaled = false;
    for (int e : emitters) {
        if (!closed_scene) break;
        double mc = 0, direct = 0, other = 0;
        for (int64_t k = outer[e]; k < outer[e + 1]; ++k) {
            if (!closed[size_t(k)]) mc += value[k];
            else (accurate(size_t(e), size_t(inner[k])) ? direct : other) += value[k];
        }
        if (direct <= 0) continue;
        double c = std::clamp((m.area[e] * (1 - ff.back[e]) - mc - other) / direct, 0.9, 1.1);
        if (c == 1.0) continue;
        for (int64_t k = outer[e]; k < outer[e + 1]; ++k)
            if (closed[size_t(k)] && accurate(size_t(e), size_t(inner[k]))) {
                value[k] = float(value[k] * c);
                coeff(size_t(inner[k]), e) = value[k];
            }
        rescaled = true;
    }
    if (rescaled) sum_closed();
    // A patch almost buried in another product (a floor patch under a block,
    // but for a sliver) has only a handful of rays that stay in the scene; where
    // its closed-form entries exceed that noisy share, they win, and the share
    // of its light that hits the backs of surfaces is what is left, and its
    // Monte Carlo part is capped (to 0) below rather than balanced: row + back
    // + escape = 1 (energy conservation) holds there too.
    //
    // A row is balanced only where its own rays measured the in-scene fraction
    // well (at least 64 of them stayed in the scene): patches buried inside other
    // products see almost only backs, and their few hits say little.
    std::vector<uint8_t> measured(n, 0);
    for (size_t i = 0; i < n; ++i) {
        if (!computed[i]) continue;
        const double share = 1 - ff.escape[i] - ff.back[i];  // as the row's rays measured it
        const double excess = accsum[i] / m.area[i] - share;
        if (excess > 0) {
            double from_back = std::min(ff.back[i], excess);
            ff.back[i] -= from_back;
            ff.escape[i] = std::max(0.0, ff.escape[i] - (excess - from_back));
            continue;
        }
        const double t = m.area[i] * share - accsum[i];
        if (share * R >= 64 && t > 1e-12 * m.area[i]) {
            measured[i] = 1;
            target[i] = t;
        }
    }
    // Rows too poorly measured to balance must still not exceed what their own
    // rays allow: scale such a row (and its column, keeping G symmetric) down to
    // A_i (1 - escape_i - back_i) minus its closed-form part (0 for the rows
    // whose closed-form part took all of it, above).
    for (size_t i = 0; i < n; ++i) {
        // Only the poorly measured rows; a well-measured row with a (noisy) negative
        // target is left as it is rather than cut off from the scene.
        if (!computed[i] || measured[i]) continue;
        double cap = std::max(0.0, m.area[i] * (1 - ff.escape[i] - ff.back[i]) - accsum[i]), mc = 0;
        for (int64_t k = outer[i]; k < outer[i + 1]; ++k)
            if (!closed[size_t(k)]) mc += value[k];
        if (mc <= cap) continue;
        double c = cap / mc;
        for (int64_t k = outer[i]; k < outer[i + 1]; ++k)
            if (!closed[size_t(k)]) {
                value[k] = float(value[k] * c);
                if (size_t(inner[k]) != i) coeff(size_t(inner[k]), int(i)) = value[k];
            }
    }
    if (opt.balance) {
        for (int iter = 0; iter < 50; ++iter) {
            check_stop();
            double worst = 0, err_sum = 0, target_sum = 0, change = 0;
            std::vector<double> nd = d;
            for (size_t i = 0; i < n; ++i) {
                if (target[i] <= 0) continue;
                double s = 0;
                for (int64_t k = outer[i]; k < outer[i + 1]; ++k)
                    if (!closed[size_t(k)]) s += double(value[k]) * d[size_t(inner[k])];
                if (s <= 0) continue;
                double row = d[i] * s;
                worst = std::max(worst, std::fabs(row - target[i]) / target[i]);
                err_sum += std::fabs(row - target[i]);
                target_sum += target[i];
                nd[i] = std::clamp(std::sqrt(d[i] * target[i] / s), 0.25, 4.0);
                change = std::max(change, std::fabs(nd[i] - d[i]));
            }
            d.swap(nd);
            ff.balance_iterations = iter + 1;
            ff.balance_error = worst;
            ff.balance_mean_error = target_sum > 0 ? err_sum / target_sum : 0;
            // A few rows in gaps between products share too few entries to meet
            // their targets (their scale factors clamp); the rest converge.
            if (worst < 1e-9 || ff.balance_mean_error < 1e-7 || change < 1e-9) break;
        }
        for (size_t i = 0; i < n; ++i)
            for (int64_t k = outer[i]; k < outer[i + 1]; ++k)
                if (!closed[size_t(k)]) value[k] = float(double(value[k]) * (d[i] * d[size_t(inner[k])]));
    }
    std::vector<uint8_t>().swap(closed);
    ff.G.swap(G);  // Eigen 3.4's SparseMatrix has no move assignment: a copy would double the peak
    ff.row_sum.assign(n, 0.0);
    for (int i = 0; i < int(n); ++i) {
        double s = 0;
        for (Eigen::SparseMatrix<float, Eigen::RowMajor, int>::InnerIterator it(ff.G, i); it; ++it) s += it.value();
        ff.row_sum[i] = s / m.area[i];
    }
    ff.rays = ray_count;
    return ff;
}

}  // namespace radsim
