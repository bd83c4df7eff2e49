#include "solvers/radiosity/matrix_free.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

#include "core/error.h"
#include "core/progress.h"
#include "core/sampling.h"
#include "solvers/lights/direct_light.h"

namespace radsim {

namespace {

// Where the rays of one shot went: patch hits, and counts that left or hit
// backs; `passed`: hits on clear panes whose ray went on through them.
struct ShotRays {
    std::vector<int> hits;
    int missed = 0, backs = 0, passed = 0;
};

// Casts shooter j's R cosine rays (sweep `sweep`; rv, hv: scratch of R)
// and records where they went.
void trace_shot(const SceneGeometry& geo, int j, int R, uint64_t seed, int sweep,
                std::vector<Ray>& rv, std::vector<Hit>& hv, ShotRays& out) {
    const PatchMesh& m = geo.mesh();
    Rng rng = stream_rng(stream_key(seed, Stream::MatrixFreeShot, uint64_t(sweep), uint64_t(j)));
    uint32_t s1 = rng.next(), s2 = rng.next();
    for (int q = 0; q < R; ++q) {
        Vec3 p = geo.sample_point(j, van_der_corput(uint32_t(q), s1), sobol2(uint32_t(q), s2));
        Vec3 d = to_world(sample_cosine_hemisphere(rng.uniform(), rng.uniform()), m.normal[j]);
        rv[q] = Ray{geo.offset(p, j), d, 0, HUGE_VAL};
    }
    geo.tracer().intersect_batch(rv.data(), size_t(R), hv.data(), false);
    for (int q = 0; q < R; ++q) {
        int i = geo.classify(rv[q], hv[q]);
        // A clear pane takes the hit and lets the ray on with the
        // probability of its (grey) transmittance at that angle, as the
        // stored rows do (hemisphere_rows.cpp, through_panes).
        bool stopped = false;
        for (int pane = 0;
             i >= 0 && i != j && m.clear(size_t(i)) && pane < SceneGeometry::kMaxPanes; ++pane) {
            out.hits.push_back(i);
            if (!(rng.uniform() < geo.transmission(i, rv[q].dir).sum() / 3)) {
                stopped = true;  // at the pane: counted there
                break;
            }
            ++out.passed;
            rv[q] = geo.beyond(rv[q], hv[q]);
            hv[q] = geo.tracer().intersect(rv[q]);
            i = geo.classify(rv[q], hv[q]);
        }
        if (stopped) continue;
        if (i == SceneGeometry::kMiss)
            ++out.missed;
        else if (i == SceneGeometry::kBack || i == j)
            ++out.backs;
        else
            out.hits.push_back(i);
    }
}

// The emitting patches' direct irradiance on every patch, by the accurate
// kernel (direct_light.h). `rays` counts its shadow rays.
std::vector<Rgb> emitters_direct(const SceneGeometry& geo, const MatrixFreeOptions& opt,
                                 std::atomic<size_t>& rays) {
    const PatchMesh& m = geo.mesh();
    const int n = int(m.size());
    std::vector<Rgb> out(size_t(n), Rgb(0.0));
    const DirectLight lights(geo);
    progress_begin("direct light", size_t(n), "patches");
    tbb::enumerable_thread_specific<DirectLight::Scratch> accs(
        [&] { return lights.make_scratch(); });
    tbb::parallel_for(tbb::blocked_range<int>(0, n, 8), [&](const tbb::blocked_range<int>& range) {
        DirectLight::Scratch& a = accs.local();
        size_t local = 0;
        for (int i = range.begin(); i != range.end(); ++i) {
            if (stop_signal()) return;
            lights.patch_factors(i, opt.emitter_points, opt.seed, opt.visibility_rays, a, &local);
            Rgb h(0.0);
            for (int e : a.touched) {
                h += m.exitance[e] * (a.sum[e] / opt.emitter_points);
                a.sum[e] = 0;
            }
            a.touched.clear();
            out[size_t(i)] = h;
            progress_add();
        }
        rays += local;
    });
    return out;
}

}  // namespace

MatrixFreeResult solve_matrix_free(const SceneGeometry& geo, const MatrixFreeOptions& opt) {
    const PatchMesh& m = geo.mesh();
    const int n = int(m.size());
    const int R = std::max(1, opt.rays_per_shot);
    MatrixFreeResult res;
    RadiositySolution& s = res.solution;
    s.method = SolverMethod::Shooting;  // report.json says matrix_free: true
    s.radiosity.assign(m.exitance.begin(), m.exitance.end());
    s.irradiance.assign(n, Rgb(0.0));
    std::vector<Rgb> unshot(n, Rgb(0.0));
    Rgb emitted(0.0), absorbed(0.0), escaped(0.0);
    Rgb crossed(0.0), diffused(0.0);  // through clear and diffusing glazing
    for (int i = 0; i < n; ++i) emitted += m.exitance[i] * m.area[i];
    const LuminaireShot* lum = opt.shot;
    if (lum && lum->irradiance.size() != size_t(n))
        throw std::logic_error("solve_matrix_free: the first shot is of another mesh");
    // Glazing: the emitting patches' direct light is shot by rays like the
    // rest (the kernel below does not say what of it crossed a pane); the
    // shots' rays cross clear panes by their transmittance, and a diffusing
    // pane sends tau H on from its twin.
    const bool glazed = m.glazed() || m.diffusing();
    // The light on patch i (irradiance h): reflected, sent on through
    // diffusing glazing, and what of it is absorbed. `power` is h A_i.
    auto receive = [&](int i, const Rgb& h, const Rgb& power) {
        s.irradiance[i] += h;
        const Rgb dB = m.reflectance[i] * h;
        s.radiosity[i] += dB;
        unshot[i] += dB;
        Rgb kept = Rgb(1.0) - m.reflectance[i];
        if (m.diffuses(size_t(i))) {
            // B_twin = ... + tau H_i (the same triangle, the same area).
            const size_t tw = size_t(m.twin[i]);
            const Rgb dT = m.diffuse_transmittance[tw] * h;
            s.radiosity[tw] += dT;
            unshot[tw] += dT;
            kept = kept - m.diffuse_transmittance[tw];
            diffused += m.diffuse_transmittance[tw] * power;
        }
        absorbed += kept * power;
    };
    std::atomic<size_t> rays{0};

    // 1. Direct light on every patch from every emitting patch, accurately
    // (without glazing), and from the luminaires and the sky.
    std::vector<Rgb> direct =
        glazed ? std::vector<Rgb>(size_t(n), Rgb(0.0)) : emitters_direct(geo, opt, rays);
    check_stop();
    Rgb received(0.0);
    for (int i = 0; i < n; ++i) {
        received += direct[i] * m.area[i];
        if (lum) direct[i] += lum->irradiance[i];
        receive(i, direct[i], direct[i] * m.area[i]);
    }
    if (glazed) {
        // The emitting patches shoot their own exitance with the rest.
        for (int i = 0; i < n; ++i) unshot[i] += m.exitance[i];
    } else {
        // What the emitting patches sent and no patch received left the
        // scene (or hit backs).
        escaped += emitted - received;
    }
    // The luminaires' flux, grey watts as LuminaireShot holds them: what
    // reached fronts is absorbed and reflected above, what reached backs is
    // absorbed, the rest left.
    if (lum) {
        emitted += Rgb(lum->emitted);
        // What crossed clear glass landed on the pane too (counted once, there).
        absorbed += Rgb(lum->back - lum->transmitted);
        escaped += Rgb(lum->escaped);
    }

    // 2. Shoot the unshot power, one hemisphere row per shot.
    auto power = [&](int i) { return m.area[i] * unshot[i].sum(); };
    const double total_emitted = emitted.sum();
    const double stop = total_emitted * std::min(opt.tolerance, opt.balance_tolerance);
    std::vector<int> shooters;
    std::vector<ShotRays> shot;
    std::vector<Rgb> amount;
    progress_begin("solve", 0, "sweeps of shots");  // open-ended: sweeps and the residual
    int sweep = 0;
    while (sweep < opt.max_sweeps) {
        double total = 0, peak = 0;
        for (int i = 0; i < n; ++i) {
            total += power(i);
            peak = std::max(peak, power(i));
        }
        s.residual = total_emitted > 0 ? total / total_emitted : 0;
        s.residual_history.push_back(s.residual);
        progress_add();
        if (total_emitted > 0) progress_residual(s.residual, stop / total_emitted);
        if (total <= stop || peak <= 0) {
            s.converged = true;
            break;
        }
        check_stop();
        // Every patch with at least half the largest unshot power shoots what it
        // holds now; rays are traced in parallel, power is applied in order.
        shooters.clear();
        for (int j = 0; j < n; ++j)
            if (power(j) >= 0.5 * peak) shooters.push_back(j);
        shot.assign(shooters.size(), ShotRays{});
        amount.resize(shooters.size());
        for (size_t k = 0; k < shooters.size(); ++k) {
            amount[k] = unshot[shooters[k]];
            unshot[shooters[k]] = Rgb(0.0);
        }
        tbb::parallel_for(tbb::blocked_range<size_t>(0, shooters.size(), 1),
                          [&](const tbb::blocked_range<size_t>& range) {
                              std::vector<Ray> rv(R);
                              std::vector<Hit> hv(R);
                              for (size_t k = range.begin(); k != range.end(); ++k) {
                                  if (stop_signal()) return;
                                  trace_shot(geo, shooters[k], R, opt.seed, sweep, rv, hv, shot[k]);
                              }
                          });
        check_stop();  // the sweep is discarded whole if a stop came during it
        rays += shooters.size() * size_t(R);
        for (size_t k = 0; k < shooters.size(); ++k) {
            const int j = shooters[k];
            // Each ray carries A_j dB_j / R of power; at patch i that is an irradiance of A_j dB_j
            // / (R A_i).
            const Rgb per_ray = amount[k] * (m.area[j] / R);
            escaped += per_ray * double(shot[k].missed);
            // Backs absorb; what passed a pane was not absorbed there.
            absorbed += per_ray * double(shot[k].backs - shot[k].passed);
            crossed += per_ray * double(shot[k].passed);
            for (int i : shot[k].hits) receive(i, per_ray / m.area[i], per_ray);
            ++res.shots;
        }
        ++sweep;
    }
    s.iterations = int(res.shots);
    res.rays = rays;
    // Grey-equivalent watts (the mean of the channels), as energy_balance reports.
    res.energy.emitted = emitted.sum() / 3;
    res.energy.absorbed = absorbed.sum() / 3;
    res.energy.escaped = escaped.sum() / 3;
    res.energy.transmitted = crossed.sum() / 3 + (lum ? lum->transmitted : 0.0);
    res.energy.diffused = diffused.sum() / 3;
    res.energy.rel_error =
        res.energy.emitted > 0
            ? std::fabs(res.energy.emitted - res.energy.absorbed - res.energy.escaped) /
                  res.energy.emitted
            : 0;
    return res;
}

}  // namespace radsim
