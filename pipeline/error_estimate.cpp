#include "pipeline/error_estimate.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.h"
#include "core/photometry.h"
#include "pipeline/effort.h"
#include "pipeline/pipeline.h"

namespace radsim {

namespace {

// The per-point bound's ingredients, in luminance (W/m²).
struct PointTerms {
    double y = 0;         // the fine reading
    double sigma2 = 0;    // sigma_h^2
    double s2 = 0;        // d^2 - sigma_h^2 - sigma_2h^2 (may be negative)
    bool judged = false;  // in the pool: not inside, not dark
};

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    const size_t mid = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + long(mid), v.end());
    return v[mid];
}

// The solver's residual, as an error of the solution (error_estimate.h).
double solver_part(const RunResult& r) {
    double rho_max = 0;
    for (const Rgb& rho : r.mesh.reflectance) rho_max = std::max(rho_max, rho.max());
    return r.solution.residual / std::max(1 - rho_max, 1e-3);
}

// The memory limit of a run made while r's matrix is still held (0: none).
double memory_left(const RunOptions& opt, const RunResult& r) {
    const double held = double(r.ff.G.nonZeros()) * (sizeof(float) + sizeof(int));
    return opt.memory_limit > 0 ? std::max(opt.memory_limit - held, 1.0) : 0.0;
}

bool meets(const SensorErrorEstimate& e, double target) {
    for (const SetErrorEstimate& s : e.sets)
        if (s.points > 0 && s.bound_rel_median > target) return false;
    return true;
}

}  // namespace

SensorErrorEstimate combine_sensor_error(const std::vector<std::vector<SensorReading>>& fine,
                                         const std::vector<std::vector<SensorReading>>& coarse,
                                         double solver_rel) {
    SensorErrorEstimate out;
    out.estimated = true;
    out.solver_rel = solver_rel;
    out.sets.resize(fine.size());
    out.bound.resize(fine.size());
    for (size_t s = 0; s < fine.size(); ++s) {
        const auto& f = fine[s];
        const auto& c = coarse[s];
        std::vector<PointTerms> t(f.size());
        double brightest = 0;
        for (size_t k = 0; k < f.size(); ++k)
            if (!f[k].inside) brightest = std::max(brightest, luminance_y(f[k].total()));
        // The pool: s^2 / Y^2 over the judged points.
        double sum = 0;
        size_t n = 0;
        for (size_t k = 0; k < f.size(); ++k) {
            PointTerms& p = t[k];
            p.y = luminance_y(f[k].total());
            const double d = p.y - luminance_y(c[k].total());
            p.sigma2 = f[k].variance();
            p.s2 = d * d - p.sigma2 - c[k].variance();
            p.judged = !f[k].inside && p.y > 1e-3 * brightest && p.y > 0;
            if (!p.judged) continue;
            const double r = p.s2 / (p.y * p.y);
            sum += r;
            ++n;
        }
        const double b2 = n > 0 ? std::max(0.0, sum / double(n)) : 0.0;
        SetErrorEstimate& e = out.sets[s];
        e.points = n;
        e.solution_rel = std::sqrt(b2);
        std::vector<double> rel;
        double g2 = 0;
        out.bound[s].assign(f.size(), std::nan(""));
        for (size_t k = 0; k < f.size(); ++k) {
            const PointTerms& p = t[k];
            if (f[k].inside) continue;
            const double u = std::sqrt(4 * p.sigma2 + std::max(b2 * p.y * p.y, p.s2)) +
                             solver_rel * std::max(p.y, 0.0);
            out.bound[s][k] = u;
            if (!p.judged) continue;
            rel.push_back(u / p.y);
            g2 += p.sigma2 / (p.y * p.y);
        }
        e.gather_rel_rms = n > 0 ? std::sqrt(g2 / double(n)) : 0;
        e.bound_rel_max = rel.empty() ? 0 : *std::max_element(rel.begin(), rel.end());
        e.bound_rel_median = median(rel);
    }
    return out;
}

void estimate_sensor_error(const Scene& scene, const RunOptions& opt, RunResult& r) {
    if (!opt.estimate_error || !opt.compute_sensors || !opt.settings.error_estimate ||
        (!r.hierarchical && r.patch_size.area <= 0))
        return;
    size_t points = 0;
    for (const auto& set : r.sensors) points += set.size();
    if (points == 0) return;
    const auto t0 = std::chrono::steady_clock::now();
    RunOptions twin;
    twin.settings = opt.settings;
    twin.memory_limit = memory_left(opt, r);  // the solve's matrix is still held
    twin.balance_tolerance = opt.balance_tolerance;
    twin.quiet_mesher = true;  // the solve has said what the mesher had to say
    Settings& st = twin.settings;
    if (r.hierarchical) {
        // The hierarchy's twin: twice the tolerance, leaves of up to 4x the
        // resolution area (its links' error and its leaves' alike).
        twin.hierarchy_coarsening = 2 * opt.hierarchy_coarsening;
    } else {
        st.max_patch_area = 4 * r.patch_size.area;
        st.max_patch_area_given = true;
        st.rays_per_patch = r.ff.rays_per_patch;
    }
    st.fix_orientation = false;  // `scene` is the repaired one when it was asked for
    // An independent seed: the two gathers' noise adds, and is subtracted.
    st.seed = opt.settings.seed ^ 0x5bd1e9955bd1e995ULL;
    RunResult coarse;
    try {
        run_pipeline(scene, twin, coarse);
    } catch (const LimitError& e) {
        // The estimate is an addition to the answer, not a condition of it.
        r.error_estimate = SensorErrorEstimate{};
        r.error_estimate.skipped = e.what();
        return;
    } catch (const InputError& e) {
        // The same where what is left of the limit holds the twin's patches
        // but not the matrix its solver needs (the solve's own settings
        // were accepted: nothing else refuses them).
        r.error_estimate = SensorErrorEstimate{};
        std::string why = e.what();
        if (why.rfind("radsim: ", 0) == 0) why = why.substr(8);
        r.error_estimate.skipped = why;
        return;
    }
    r.error_estimate = combine_sensor_error(r.sensors, coarse.sensors, solver_part(r));
    r.error_estimate.coarse_patch_area =
        r.hierarchical ? coarse.hierarchy.resolution_area : st.max_patch_area;
    r.error_estimate.coarse_patches = coarse.mesh.size();
    r.rays += coarse.rays;
    r.error_estimate.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.timings.push_back({"error_estimate", r.error_estimate.seconds});
}

void refine_to_target(const Scene& scene, const RunOptions& opt, RunResult& r) {
    if (!r.error_estimate.estimated || !opt.refine_to_target) return;
    const double target = std::max(target_error(opt.settings), kMinTarget);
    auto finish = [&](const char* why) {
        r.error_estimate.target_rel = target;
        r.error_estimate.met = meets(r.error_estimate, target);
        r.error_estimate.stopped = why;
    };
    if (meets(r.error_estimate, target)) return finish("met");
    if (opt.settings.refine_passes > 0) return finish("not_refined");
    for (int level = 1; level <= kRefineLevels; ++level) {
        if (!r.solution.converged) return finish("not_converged");
        if (4.0 * double(r.mesh.size()) > (r.hierarchical ? kRefineLeaves : kRefinePatches))
            return finish("patch_budget");
        check_stop();
        RunOptions finer;
        finer.settings = opt.settings;
        finer.memory_limit = memory_left(opt, r);  // r's matrix is held until adopted
        finer.balance_tolerance = opt.balance_tolerance;
        finer.quiet_mesher = true;
        Settings& st = finer.settings;
        const double coarsening = std::pow(0.5, level) * opt.hierarchy_coarsening;
        if (r.hierarchical) {
            finer.hierarchy_coarsening = coarsening;  // half the tolerance, a quarter of the area
        } else {
            st.max_patch_area = r.patch_size.area / 4;
            st.max_patch_area_given = true;
        }
        st.fix_orientation = false;
        // Independent of the run it is compared with (as the twin is).
        st.seed = opt.settings.seed ^ (0x2545f4914f6cdd1dULL * uint64_t(level));
        RunResult next;
        try {
            run_pipeline(scene, finer, next);
        } catch (const LimitError&) {
            return finish("memory");
        } catch (const InputError&) {
            // Its matrix does not fit and its solver needs it (the solve's
            // own settings were accepted at the coarser patches).
            return finish("memory");
        }
        SensorErrorEstimate e = combine_sensor_error(next.sensors, r.sensors, solver_part(next));
        e.coarse_patch_area = r.hierarchical ? r.hierarchy.resolution_area : r.patch_size.area;
        e.coarse_patches = r.mesh.size();
        e.levels = level;
        adopt_run(scene, r, next);
        // What the estimate cost: every run before the adopted one.
        e.seconds = r.timings.back().second;
        r.error_estimate = std::move(e);
        if (meets(r.error_estimate, target)) return finish("met");
    }
    finish("levels");
}

}  // namespace radsim
