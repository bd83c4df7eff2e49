// `radsim bench direct`: the direct pass of the form factors (the emitters'
// light on every patch, direct_light.h) against brute force.
//
// Per receiver patch the brute force is the textbook estimator of the
// area-to-area factor with visibility: random points on the patch, random
// points on the emitting surface chosen by area, one shadow ray each,
// A_e cos cos / (pi r²) averaged. Nothing of it is shared with the direct
// pass (no closed forms, no shaft culling, no coarse visibility test, no
// stratification), so the two check each other. A third figure needs no
// receiver at all: the emitters' own cosine rays, counted where they land on
// a receiver's front, give sum_r A_r F_{r->e} = A_e F_{e->receivers} by
// reciprocity.
//
// Per scene: the direct pass' time and shadow rays, the area-weighted sum of
// the factors (radsim, brute force with its standard error, the emitters'
// rays), and the per-patch relative RMS difference against the brute force
// with the brute force's own share of it (its variance), so that what is
// radsim's follows as sqrt(diff² - noise²). Table: OUT/direct.csv.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "bench/bench.h"
#include "bench/bench_util.h"
#include "core/error.h"
#include "core/sampling.h"
#include "core/scene_reader.h"
#include "meshing/mesher.h"
#include "pipeline/bundled_data.h"
#include "solvers/geometry/visibility.h"
#include "solvers/lights/direct_light.h"
#include "solvers/radiosity/form_factors.h"

namespace radsim {

namespace {

struct DirectFigures {
    double radsim = 0, brute = 0, brute_sigma = 0, emitters = 0;
    double diff_rms = 0, noise_rms = 0;  // per patch, relative, area-weighted
};

// Brute force at `points` random points of each receiver, `samples` emitter points each.
DirectFigures compare(const SceneGeometry& geo, const FormFactors& ff, int points, int samples) {
    const PatchMesh& m = geo.mesh();
    std::vector<int> em;
    std::vector<double> cdf;
    double lamp_area = 0;
    for (size_t i = 0; i < m.size(); ++i)
        if (!m.exitance[i].is_zero()) {
            em.push_back(int(i));
            lamp_area += m.area[i];
            cdf.push_back(lamp_area);
        }
    for (double& c : cdf) c /= lamp_area;
    DirectFigures d;
    if (em.empty()) return d;
    std::vector<double> got(m.size(), 0), mean(m.size(), 0), var(m.size(), 0);
    // Every parallel loop below polls the stop flag per item (core/error.h).
    tbb::parallel_for(size_t(0), m.size(), [&](size_t r) {
        if (!m.exitance[r].is_zero() || stop_signal()) return;
        for (Eigen::SparseMatrix<float, Eigen::RowMajor, int>::InnerIterator it(ff.G, int(r)); it;
             ++it)
            if (!m.exitance[size_t(it.col())].is_zero()) got[r] += it.value();
        got[r] /= m.area[r];
        Rng rng(0xb27e, r + 1);
        double s = 0, s2 = 0;
        for (int k = 0; k < points; ++k) {
            const Vec3 p =
                geo.offset(geo.sample_point(int(r), rng.uniform(), rng.uniform()), int(r));
            double sk = 0;
            for (int j = 0; j < samples; ++j) {
                size_t idx =
                    size_t(std::lower_bound(cdf.begin(), cdf.end(), rng.uniform()) - cdf.begin());
                const int e = em[std::min(idx, em.size() - 1)];
                const Vec3 q = geo.sample_point(e, rng.uniform(), rng.uniform());
                const Vec3 dv = q - p;
                const double r2 = length2(dv), cp = dot(dv, m.normal[r]),
                             ce = -dot(dv, m.normal[size_t(e)]);
                if (!(r2 > 0) || cp <= 0 || ce <= 0) continue;
                Ray ray{p, dv, 0, 1 - geo.epsilon() / std::sqrt(r2)};
                if (ray.tfar > 0 && blocked_short_of(geo, ray, m.region[size_t(e)])) continue;
                sk += cp * ce / (r2 * r2) * kInvPi * lamp_area;
            }
            sk /= samples;
            s += sk;
            s2 += sk * sk;
        }
        mean[r] = s / points;
        var[r] = std::max(0.0, s2 / points - mean[r] * mean[r]) / std::max(points - 1, 1);
    });
    check_stop();
    double var_total = 0, sq = 0, sqn = 0, norm = 0;
    for (size_t r = 0; r < m.size(); ++r) {
        if (!m.exitance[r].is_zero()) continue;
        d.radsim += got[r] * m.area[r];
        d.brute += mean[r] * m.area[r];
        var_total += var[r] * m.area[r] * m.area[r];
        sq += (got[r] - mean[r]) * (got[r] - mean[r]) * m.area[r];
        sqn += var[r] * m.area[r];
        norm += mean[r] * mean[r] * m.area[r];
    }
    d.brute_sigma = std::sqrt(var_total);
    d.diff_rms = norm > 0 ? std::sqrt(sq / norm) : 0;
    d.noise_rms = norm > 0 ? std::sqrt(sqn / norm) : 0;
    // The emitters' cosine rays: the share of A_e that lands on a receiver's front.
    std::vector<double> landed(em.size(), 0);
    const int rays = 65536;
    tbb::parallel_for(size_t(0), em.size(), [&](size_t k) {
        if (stop_signal()) return;
        const int e = em[k];
        Rng rng(0x5eed, uint64_t(e) + 1);
        int hit = 0;
        for (int i = 0; i < rays; ++i) {
            Vec3 p = geo.offset(geo.sample_point(e, rng.uniform(), rng.uniform()), e);
            Vec3 dir = to_world(sample_cosine_hemisphere(rng.uniform(), rng.uniform()),
                                m.normal[size_t(e)]);
            Ray ray{p, dir, 0, HUGE_VAL};
            int j = geo.classify(ray, geo.tracer().intersect(ray));
            hit += j >= 0 && m.exitance[size_t(j)].is_zero();
        }
        landed[k] = m.area[size_t(e)] * double(hit) / rays;
    });
    check_stop();
    for (double v : landed) d.emitters += v;
    return d;
}

}  // namespace

int bench_direct(const std::string& out, const std::vector<std::string>& scenes) {
    using namespace bench;
    std::ofstream csv(out + "/direct.csv");
    csv << "scene,patches,emitting,points,direct_s,rays,sum_radsim,sum_brute,sum_brute_sigma,sum_"
           "emitter_rays,"
           "patch_rel_rms_diff,patch_rel_rms_brute_noise,patch_rel_rms_radsim\n";
    std::printf("%-16s %8s %5s %6s %8s %11s %11s %11s %9s %11s %8s %8s %8s\n", "scene", "patches",
                "emit", "points", "direct_s", "rays", "sum_radsim", "sum_brute", "sigma",
                "sum_emitrays", "diff", "noise", "radsim");
    std::string data = bundled_scene_path();
    data = data.substr(0, data.rfind("/cornell-box/"));
    for (const std::string& name : scenes) {
        Scene scene = read_scene_file(bench_scene_file(data, name));
        MeshingOptions mo;
        mo.max_patch_area = scene.settings.max_patch_area;
        PatchMesh mesh = mesh_scene(scene, mo);
        SceneGeometry geo(mesh);
        // The direct pass alone: the hemisphere rows at 16 rays only keep the
        // matrix complete; the direct entries do not depend on them.
        FormFactorOptions fo;
        fo.seed = scene.settings.seed;
        fo.rays_per_patch = 16;
        fo.skip_unlit = false;
        FormFactorOptions none = fo;
        none.accurate_direct = false;
        auto t0 = std::chrono::steady_clock::now();
        FormFactors base = compute_form_factors(geo, none);
        double t_rows =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        t0 = std::chrono::steady_clock::now();
        FormFactors ff = compute_form_factors(geo, fo);
        double t_all = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double seconds = std::max(0.0, t_all - t_rows);
        const size_t rays = ff.rays > base.rays ? ff.rays - base.rays : 0;
        const int points = 128;
        DirectFigures d = compare(geo, ff, points, 64);
        const double own =
            std::sqrt(std::max(0.0, d.diff_rms * d.diff_rms - d.noise_rms * d.noise_rms));
        std::printf(
            "%-16s %8zu %5zu %6d %8.2f %11zu %11.5g %11.5g %9.2g %11.5g %8.4f %8.4f %8.4f\n",
            name.c_str(), mesh.size(), ff.emitter_patches, ff.emitter_points, seconds, rays,
            d.radsim, d.brute, d.brute_sigma, d.emitters, d.diff_rms, d.noise_rms, own);
        csv << name << "," << mesh.size() << "," << ff.emitter_patches << "," << ff.emitter_points
            << "," << seconds << "," << rays << "," << d.radsim << "," << d.brute << ","
            << d.brute_sigma << "," << d.emitters << "," << d.diff_rms << "," << d.noise_rms << ","
            << own << "\n";
        std::fflush(stdout);
    }
    std::printf(
        "(sums: sum_r A_r F_{r->emitters} in m²; brute force: random points x 64 random emitter "
        "points per\n"
        " patch, sigma its standard error; emitrays: 65536 cosine rays per emitter patch; "
        "per-patch columns:\n"
        " relative RMS, area-weighted, of radsim - brute, of the brute force's own noise, and "
        "radsim's part)\n");
    std::printf("wrote %s/direct.csv\n", out.c_str());
    return 0;
}

}  // namespace radsim
