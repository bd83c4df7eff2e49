#include "solvers/radiosity/radiosity_solver.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <Eigen/IterativeLinearSolvers>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>

#include "core/check.h"
#include "core/error.h"
#include "core/progress.h"

namespace radsim {

namespace {

using Csr = Eigen::SparseMatrix<float, Eigen::RowMajor, int>;

// (G x)_i / A_i for row i, accumulated in double.
inline Rgb row_gather(const Csr& G, int i, const std::vector<Rgb>& x) {
    const int* outer = G.outerIndexPtr();
    const int* col = G.innerIndexPtr();
    const float* val = G.valuePtr();
    double r = 0, g = 0, b = 0;
    for (int k = outer[i]; k < outer[i + 1]; ++k) {
        const Rgb& v = x[col[k]];
        double w = val[k];
        r += w * v.r;
        g += w * v.g;
        b += w * v.b;
    }
    return {r, g, b};
}

// What patch i sends on of the radiosities B: rho_i H_i, and on a pane of
// diffusing glazing also tau_i H_twin(i), the irradiance on its other face
// carried through (PatchMesh::diffuse_transmittance).
inline Rgb scattered(const PatchMesh& m, const Csr& G, int i, const std::vector<Rgb>& B) {
    Rgb out = m.reflectance[i] * (row_gather(G, i, B) / m.area[i]);
    if (m.diffuses(size_t(i))) {
        const int t = m.twin[i];
        out += m.diffuse_transmittance[i] * (row_gather(G, t, B) / m.area[t]);
    }
    return out;
}

double emitted_power(const PatchMesh& m) {
    double e = 0;
    for (size_t i = 0; i < m.size(); ++i) e += m.area[i] * m.exitance[i].sum();
    return e;
}

// Absolute and signed area-weighted sums of a residual r_i = E_i + rho_i H_i
// (+ tau_i H_twin(i)) - B_i.
struct ResidualSums {
    double abs = 0, sgn = 0;
    void add(double area, const Rgb& r) {
        abs += area * (std::fabs(r.r) + std::fabs(r.g) + std::fabs(r.b));
        sgn += area * r.sum();
    }
    ResidualSums operator+(const ResidualSums& o) const { return {abs + o.abs, sgn + o.sgn}; }
};

// Rows in fixed chunks, summed in a fixed tree: the same sums for any thread count.
constexpr int kRowGrain = 1024;

// The residual sums of B in one parallel matvec.
ResidualSums residual_sums(const PatchMesh& m, const FormFactors& ff, const std::vector<Rgb>& B) {
    return tbb::parallel_deterministic_reduce(
        tbb::blocked_range<int>(0, int(m.size()), kRowGrain), ResidualSums{},
        [&](const tbb::blocked_range<int>& r, ResidualSums acc) {
            for (int i = r.begin(); i != r.end(); ++i)
                acc.add(m.area[i], m.exitance[i] + scattered(m, ff.G, i, B) - B[i]);
            return acc;
        },
        std::plus<ResidualSums>());
}

struct Monitor {
    const PatchMesh& m;
    const FormFactors& ff;
    const SolveOptions& opt;
    double emitted;
    std::chrono::steady_clock::time_point last_checkpoint = std::chrono::steady_clock::now();
    // At an iteration boundary: hand the state to the checkpoint when it is due
    // or a stop was requested, then honour the stop.
    void boundary(const RadiositySolution& s, long iterations, const std::vector<Rgb>* unshot) {
        bool due = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint)
                       .count() > opt.checkpoint_interval_s;
        if (opt.checkpoint && (due || stop_signal())) save(s, iterations, unshot);
        check_stop();
    }
    void save(const RadiositySolution& s, long iterations, const std::vector<Rgb>* unshot) {
        if (!opt.checkpoint) return;
        SolverState st;
        st.method = opt.method;
        st.iterations = iterations;
        st.radiosity = s.radiosity;
        if (unshot) st.unshot = *unshot;
        opt.checkpoint(st);
        last_checkpoint = std::chrono::steady_clock::now();
    }
    // True when B meets both criteria; records the residual.
    bool done(const std::vector<Rgb>& B, RadiositySolution& s) {
        return record(residual_sums(m, ff, B), s);
    }
    // The same for residual sums computed elsewhere (in a Jacobi sweep).
    bool record(const ResidualSums& r, RadiositySolution& s) {
        s.residual = emitted > 0 ? r.abs / emitted : 0;
        s.residual_history.push_back(s.residual);
        double bal = emitted > 0 ? std::fabs(r.sgn) / emitted : 0;
        return s.residual <= opt.tolerance && bal <= opt.balance_tolerance;
    }
    // At the end of a sweep: records the residual, shows it on the progress
    // line, and says whether the solve has converged.
    bool after_sweep(const ResidualSums& r, RadiositySolution& s) {
        const bool met = record(r, s);
        progress_add();
        progress_residual(s.residual, opt.tolerance);
        if (met) s.converged = true;
        return met;
    }
};

void solve_jacobi(const PatchMesh& m, const FormFactors& ff, const SolveOptions& opt,
                  RadiositySolution& s, Monitor& mon) {
    // Jacobi on radiosity: B^{k+1} = E + rho (G B^k)/A. Equivalent to Jacobi
    // on power P = A B (the chapter's formulation), since A is diagonal. The
    // sweep's own difference B^{k+1} - B^k is the residual of B^k, so one
    // matvec per sweep gives both.
    const int n = int(m.size());
    std::vector<Rgb> next(n);
    while (s.iterations < opt.max_iterations) {
        const ResidualSums res = tbb::parallel_deterministic_reduce(
            tbb::blocked_range<int>(0, n, kRowGrain), ResidualSums{},
            [&](const tbb::blocked_range<int>& r, ResidualSums acc) {
                for (int i = r.begin(); i != r.end(); ++i) {
                    next[i] = m.exitance[i] + scattered(m, ff.G, i, s.radiosity);
                    acc.add(m.area[i], next[i] - s.radiosity[i]);
                }
                return acc;
            },
            std::plus<ResidualSums>());
        if (mon.after_sweep(res, s)) return;
        mon.boundary(s, s.iterations, nullptr);
        s.radiosity.swap(next);
        s.iterations++;
    }
    s.converged = mon.done(s.radiosity, s);
}

void solve_gauss_seidel(const PatchMesh& m, const FormFactors& ff, const SolveOptions& opt,
                        RadiositySolution& s, Monitor& mon) {
    const int n = int(m.size());
    while (s.iterations < opt.max_iterations) {
        if (mon.after_sweep(residual_sums(m, ff, s.radiosity), s)) return;
        mon.boundary(s, s.iterations, nullptr);
        for (int i = 0; i < n; ++i)
            if (!m.reflectance[i].is_zero() || m.diffuses(size_t(i)))
                s.radiosity[i] = m.exitance[i] + scattered(m, ff.G, i, s.radiosity);
        s.iterations++;
    }
    s.converged = mon.done(s.radiosity, s);
}

void solve_shooting(const PatchMesh& m, const FormFactors& ff, const SolveOptions& opt,
                    RadiositySolution& s, Monitor& mon) {
    // Progressive refinement (Cohen et al. 1988): shoot unshot power;
    // B_i += rho_i F_ij dB_j A_j / A_i = rho_i G_ji dB_j / A_i by reciprocity,
    // from row j of the symmetric G. Southwell's order (most unshot power
    // first) is approximated by sweeps with a halving threshold: every patch
    // holding at least half the current maximum is shot, which keeps the order
    // without a priority queue update per receiver.
    const int n = int(m.size());
    std::vector<Rgb> unshot(m.exitance.begin(), m.exitance.end());
    if (opt.resume && opt.resume->unshot.size() == size_t(n)) unshot = opt.resume->unshot;
    auto power = [&](int i) { return m.area[i] * unshot[i].sum(); };
    const int* outer = ff.G.outerIndexPtr();
    const int* col = ff.G.innerIndexPtr();
    const float* val = ff.G.valuePtr();
    const double stop = mon.emitted * std::min(opt.tolerance, opt.balance_tolerance) * 0.5;
    const long max_shots = long(opt.max_iterations) * std::max(n, 1);
    long shots = opt.resume ? opt.resume->iterations : 0;
    while (shots < max_shots) {
        double total = 0, peak = 0;
        for (int i = 0; i < n; ++i) {
            double p = power(i);
            total += p;
            peak = std::max(peak, p);
        }
        s.residual_history.push_back(mon.emitted > 0 ? total / mon.emitted : 0);
        progress_add();  // a sweep of shots
        if (mon.emitted > 0) progress_residual(total / mon.emitted, stop / mon.emitted);
        if (total <= stop) {
            if (mon.done(s.radiosity, s)) {
                s.converged = true;
                break;
            }
            s.residual_history.pop_back();
        }
        if (peak <= 0) break;
        mon.boundary(s, shots, &unshot);
        const double threshold = 0.5 * peak;
        // The iteration limit is checked between sweeps only, so that every
        // stop (and checkpoint) falls on a sweep boundary.
        for (int j = 0; j < n; ++j) {
            if (power(j) < threshold) continue;
            Rgb u = unshot[j];
            unshot[j] = Rgb(0.0);
            for (int k = outer[j]; k < outer[j + 1]; ++k) {
                int i = col[k];
                const Rgb dH = u * (double(val[k]) / m.area[i]);
                Rgb dB = m.reflectance[i] * dH;
                s.radiosity[i] += dB;
                unshot[i] += dB;
                if (m.diffuses(size_t(i))) {  // and through the pane, from its other face
                    const int t = m.twin[i];
                    dB = m.diffuse_transmittance[t] * dH;
                    s.radiosity[t] += dB;
                    unshot[t] += dB;
                }
            }
            ++shots;
        }
    }
    if (!s.converged) s.converged = mon.done(s.radiosity, s);
    s.iterations = int(std::min<long>(shots, 2147483647L));
    mon.save(s, shots, &unshot);
}

using RowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

// Solves K B = E for channel c of s.radiosity from its current values, in
// chunks of 20 iterations restarted from the last iterate, so that a stop
// request is honoured.
void bicgstab_channel(const RowMatrix& K, const PatchMesh& m, const SolveOptions& opt,
                      RadiositySolution& s, int c) {
    const int n = int(m.size());
    Eigen::BiCGSTAB<RowMatrix> solver;
    solver.setTolerance(std::min(opt.tolerance, opt.balance_tolerance) * 1e-2);
    solver.compute(K);
    Eigen::VectorXd e(n), x(n);
    for (int i = 0; i < n; ++i) {
        e[i] = m.exitance[i][c];
        x[i] = s.radiosity[i][c];
    }
    int done = 0;
    while (done < opt.max_iterations) {
        solver.setMaxIterations(std::min(20, opt.max_iterations - done));
        x = solver.solveWithGuess(e, x);
        done += int(solver.iterations());
        progress_add(size_t(solver.iterations()));
        if (solver.info() == Eigen::Success || solver.iterations() == 0) break;
        check_stop();
    }
    for (int i = 0; i < n; ++i) s.radiosity[i][c] = x[i];
    s.iterations = std::max(s.iterations, done);
}

// BiCGSTAB's channel c for a mesh with diffusing glazing: K = I - diag(rho/A) G
// - diag(tau/A) P G (P: the twin permutation), built from triplets since a
// pane's row merges two rows of G.
void solve_bicgstab_diffusing(const PatchMesh& m, const FormFactors& ff, const SolveOptions& opt,
                              RadiositySolution& s, int c) {
    const int n = int(m.size());
    std::vector<Eigen::Triplet<double, int>> t;
    t.reserve(size_t(ff.G.nonZeros()) + size_t(n));
    for (int i = 0; i < n; ++i) {
        t.emplace_back(i, i, 1.0);
        const double f = m.reflectance[i][c] / m.area[i];
        if (f != 0)
            for (Csr::InnerIterator it(ff.G, i); it; ++it)
                t.emplace_back(i, int(it.col()), -f * it.value());
        if (m.diffuses(size_t(i))) {
            const int tw = m.twin[i];
            const double g = m.diffuse_transmittance[i][c] / m.area[tw];
            for (Csr::InnerIterator it(ff.G, tw); it; ++it)
                t.emplace_back(i, int(it.col()), -g * it.value());
        }
    }
    RowMatrix K(n, n);
    K.setFromTriplets(t.begin(), t.end());
    bicgstab_channel(K, m, opt, s, c);
}

void solve_bicgstab(const PatchMesh& m, const FormFactors& ff, const SolveOptions& opt,
                    RadiositySolution& s, Monitor& mon) {
    // Krylov solve of (I - diag(rho/A) G) B = E, one channel at a time (Eigen's BiCGSTAB).
    const int n = int(m.size());
    for (int c = 0; c < 3; ++c) {
        check_stop();
        // K = I - diag(rho/A) G, written straight into compressed rows (G's
        // pattern plus the diagonal; 12 bytes per nonzero, no triplets). A
        // diffusing pane's row also takes - tau/A times its twin's row of G.
        if (m.diffusing()) {
            solve_bicgstab_diffusing(m, ff, opt, s, c);
            continue;
        }
        RowMatrix K(n, n);
        K.resizeNonZeros(ff.G.nonZeros() + n);
        int* ko = K.outerIndexPtr();
        int* ki = K.innerIndexPtr();
        double* kv = K.valuePtr();
        int k = 0;
        for (int i = 0; i < n; ++i) {
            ko[i] = k;
            const double f = m.reflectance[i][c] / m.area[i];
            bool diagonal = false;
            for (Csr::InnerIterator it(ff.G, i); it; ++it) {
                if (!diagonal && it.col() >= i) {
                    ki[k] = i;
                    kv[k++] = 1.0;
                    diagonal = true;
                }
                if (it.col() == i)
                    kv[k - 1] -= f * it.value();
                else
                    ki[k] = it.col(), kv[k++] = -f * it.value();
            }
            if (!diagonal) ki[k] = i, kv[k++] = 1.0;
        }
        ko[n] = k;
        K.resizeNonZeros(k);
        bicgstab_channel(K, m, opt, s, c);
    }
    s.converged = mon.done(s.radiosity, s);
}

}  // namespace

std::vector<Rgb> gather_irradiance(const PatchMesh& m, const FormFactors& ff,
                                   const std::vector<Rgb>& B) {
    std::vector<Rgb> H(m.size());
    tbb::parallel_for(tbb::blocked_range<int>(0, int(m.size()), 256),
                      [&](const tbb::blocked_range<int>& r) {
                          for (int i = r.begin(); i != r.end(); ++i)
                              H[i] = row_gather(ff.G, i, B) / m.area[i];
                      });
    return H;
}

double relative_residual(const PatchMesh& m, const FormFactors& ff, const std::vector<Rgb>& B) {
    const double e = emitted_power(m);
    return e > 0 ? residual_sums(m, ff, B).abs / e : 0;
}

EnergyBalance energy_balance(const PatchMesh& m, const FormFactors& ff, const std::vector<Rgb>& B,
                             const std::vector<Rgb>& H) {
    EnergyBalance eb;
    for (size_t i = 0; i < m.size(); ++i) {
        eb.emitted += m.area[i] * m.exitance[i].sum();
        // A diffusing pane sends tau H on from its other face: not absorbed.
        Rgb absorbed = (Rgb(1.0) - m.reflectance[i]) * H[i];
        if (m.diffuses(i)) {
            absorbed = absorbed - m.diffuse_transmittance[i] * H[i];
            eb.diffused += m.area[i] * (m.diffuse_transmittance[i] * H[i]).sum();
        }
        // What crossed clear glass reached the pane too, whose H holds it:
        // it is not the pane's to absorb (FormFactorStats::through).
        const double out = m.area[i] * B[i].sum(),
                     through = ff.through.empty() ? 0.0 : out * ff.through[i];
        eb.absorbed += m.area[i] * absorbed.sum() + out * ff.back[i] - through;
        eb.transmitted += through;
        // A row within float rounding of conservation (row_balance.cpp)
        // counts as it is; one further past it creates light.
        const double leave = ff.kept(i) + ff.escape[i] - ff.row_sum[i];  // 1 - row - back + through
        if (leave >= -1e-5)
            eb.escaped += out * leave;
        else
            eb.excess -= out * leave;
        eb.escaped_rays += out * ff.escape[i];
    }
    // Report per-channel sums divided by 3 so the figures are in W of grey-equivalent flux.
    eb.emitted /= 3;
    eb.absorbed /= 3;
    eb.escaped /= 3;
    eb.excess /= 3;
    eb.escaped_rays /= 3;
    eb.transmitted /= 3;
    eb.diffused /= 3;
    eb.rel_error =
        eb.emitted > 0 ? std::fabs(eb.emitted - eb.absorbed - eb.escaped) / eb.emitted : 0;
    // Within the balance's own resolution (1e-6 of the emitted light, the
    // solvers' balance tolerance) a closed room's escaped light is 0, not
    // the rounding of its row sums, of either sign.
    if (std::fabs(eb.escaped) <= 1e-6 * eb.emitted) eb.escaped = 0;
    return eb;
}

RadiositySolution solve_radiosity(const PatchMesh& m, const FormFactors& ff,
                                  const SolveOptions& opt) {
    RadiositySolution s;
    s.method = opt.method;
    s.radiosity.assign(m.exitance.begin(), m.exitance.end());
    if (opt.resume) {
        if (opt.resume->method != opt.method || opt.resume->radiosity.size() != m.size())
            throw InputError("checkpoint: it was written by solver '" +
                             std::string(solver_name(opt.resume->method)) + "' for " +
                             std::to_string(opt.resume->radiosity.size()) + " patches, not '" +
                             solver_name(opt.method) + "' for " + std::to_string(m.size()));
        s.radiosity = opt.resume->radiosity;
        s.iterations = int(opt.resume->iterations);
    }
    Monitor mon{m, ff, opt, emitted_power(m)};
    // Open-ended (total 0): the display shows the count and the residual.
    progress_begin("solve", 0,
                   opt.method == SolverMethod::Shooting   ? "sweeps of shots"
                   : opt.method == SolverMethod::BiCGSTAB ? "iterations"
                                                          : "sweeps");
    switch (opt.method) {
        case SolverMethod::Jacobi:
            solve_jacobi(m, ff, opt, s, mon);
            break;
        case SolverMethod::GaussSeidel:
            solve_gauss_seidel(m, ff, opt, s, mon);
            break;
        case SolverMethod::Shooting:
            solve_shooting(m, ff, opt, s, mon);
            break;
        case SolverMethod::BiCGSTAB:
            solve_bicgstab(m, ff, opt, s, mon);
            break;
    }
    if (opt.method != SolverMethod::Shooting) mon.save(s, s.iterations, nullptr);
    s.irradiance = gather_irradiance(m, ff, s.radiosity);
    for (size_t i = 0; i < m.size() && RADSIM_DCHECK_ENABLED; ++i)
        RADSIM_DCHECK(std::isfinite(s.radiosity[i].sum()) && std::isfinite(s.irradiance[i].sum()),
                      "finite radiosity");
    return s;
}

}  // namespace radsim
