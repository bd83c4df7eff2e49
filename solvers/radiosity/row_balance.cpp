// Stage 5 of the form factors (form_factor_stages.h): every row of G made to
// sum to what its own rays measured, A_i (1 - escape_i - back_i + through_i)
// (FormFactorStats::kept), so that a closed room conserves energy exactly
// (row + back + escape = 1, plus what crossed clear glass).
#include <algorithm>
#include <cmath>
#include <map>

#include "core/error.h"
#include "core/progress.h"
#include "solvers/radiosity/form_factor_stages.h"

namespace radsim::ff_detail {

namespace {

// The compressed rows of G, written in place.
struct Rows {
    const int* outer;
    const int* inner;
    float* value;
    // G(r, c), which must be stored.
    float& coeff(size_t r, int c) const {
        const int* b = inner + outer[r];
        const int* e = inner + outer[r + 1];
        return value[std::lower_bound(b, e, c) - inner];
    }
};

// Sum of each row's closed-form entries.
std::vector<double> closed_sums(const Rows& g, size_t n, const std::vector<uint8_t>& closed) {
    std::vector<double> s(n, 0.0);
    for (size_t i = 0; i < n; ++i)
        for (int64_t k = g.outer[i]; k < g.outer[i + 1]; ++k)
            if (closed[size_t(k)]) s[i] += g.value[k];
    return s;
}

// In a closed scene an emitter's row must sum to 1 - back_e; rescale its
// direct-light entries (and their mirror) by what their quadrature missed,
// within ±10%. Closed means that no ray of any row escaped: one emitter patch
// whose few rays happened to miss an opening proves nothing. Returns whether
// any entry changed.
bool rescale_emitter_rows(const PatchMesh& m, const FormFactorOptions& opt, const RowKinds& kinds,
                          const Rows& g, const std::vector<uint8_t>& closed,
                          const FormFactorStats& ff) {
    bool closed_scene = opt.accurate_direct;
    for (size_t i = 0; i < m.size() && closed_scene; ++i) closed_scene = ff.escape[i] == 0;
    if (!closed_scene) return false;
    bool rescaled = false;
    for (int e : kinds.emitters) {
        double mc = 0, direct = 0, other = 0;
        for (int64_t k = g.outer[e]; k < g.outer[e + 1]; ++k) {
            if (!closed[size_t(k)])
                mc += g.value[k];
            else
                (kinds.accurate(size_t(e), size_t(g.inner[k])) ? direct : other) += g.value[k];
        }
        if (direct <= 0) continue;
        double c = std::clamp((m.area[e] * ff.kept(size_t(e)) - mc - other) / direct, 0.9, 1.1);
        if (c == 1.0) continue;
        for (int64_t k = g.outer[e]; k < g.outer[e + 1]; ++k)
            if (closed[size_t(k)] && kinds.accurate(size_t(e), size_t(g.inner[k]))) {
                g.value[k] = float(g.value[k] * c);
                g.coeff(size_t(g.inner[k]), e) = g.value[k];
            }
        rescaled = true;
    }
    return rescaled;
}

// The target of each well-measured row's Monte Carlo part, t_i = A_i share_i
// - closed-form part, where share_i = 1 - escape_i - back_i as its rays
// measured it; -1 for the rows not balanced. A row is balanced only where at
// least 64 of its rays stayed in the scene: patches buried inside other
// products see almost only backs, and their few hits say little. Where a
// row's closed-form entries exceed its noisy share (a floor patch almost
// buried under a block), they win: the share that hits the backs of surfaces
// is what is left (row + back + escape = 1 holds there too).
std::vector<double> row_targets(const PatchMesh& m, const std::vector<uint8_t>& computed,
                                int rays_per_row, const std::vector<double>& closed_sum,
                                FormFactorStats& ff) {
    std::vector<double> target(m.size(), -1);
    for (size_t i = 0; i < m.size(); ++i) {
        if (!computed[i]) continue;
        const double share = ff.kept(i);
        const double excess = closed_sum[i] / m.area[i] - share;
        if (excess > 0) {
            double from_back = std::min(ff.back[i], excess);
            ff.back[i] -= from_back;
            ff.escape[i] = std::max(0.0, ff.escape[i] - (excess - from_back));
            continue;
        }
        const double t = m.area[i] * share - closed_sum[i];
        if (share * rays_per_row >= 64 && t > 1e-12 * m.area[i]) target[i] = t;
    }
    return target;
}

// Rows too poorly measured to balance (computed, no target) must still not
// exceed what their own rays allow: their Monte Carlo part (and its mirror in
// the columns, keeping G symmetric) is scaled down to A_i (1 - escape_i -
// back_i) minus the closed-form part. A well-measured row with a (noisy)
// negative target is left as it is rather than cut off from the scene.
void cap_poor_rows(const PatchMesh& m, const std::vector<uint8_t>& computed,
                   const std::vector<double>& target, const std::vector<double>& closed_sum,
                   const Rows& g, const std::vector<uint8_t>& closed, const FormFactorStats& ff) {
    for (size_t i = 0; i < m.size(); ++i) {
        if (!computed[i] || target[i] > 0) continue;
        double cap = std::max(0.0, m.area[i] * ff.kept(i) - closed_sum[i]), mc = 0;
        for (int64_t k = g.outer[i]; k < g.outer[i + 1]; ++k)
            if (!closed[size_t(k)]) mc += g.value[k];
        if (mc <= cap) continue;
        double c = cap / mc;
        for (int64_t k = g.outer[i]; k < g.outer[i + 1]; ++k)
            if (!closed[size_t(k)]) {
                g.value[k] = float(g.value[k] * c);
                if (size_t(g.inner[k]) != i) g.coeff(size_t(g.inner[k]), int(i)) = g.value[k];
            }
    }
}

// Symmetric Sinkhorn scaling of the Monte Carlo entries (Knight 2008, "The
// Sinkhorn-Knopp algorithm: convergence and applications"): d with
// d_i sum_j G_ij d_j = t_i for the rows with a target, G <- D G D.
constexpr int kSinkhornIterations = 50;

void sinkhorn(size_t n, const std::vector<double>& target, const Rows& g,
              const std::vector<uint8_t>& closed, FormFactorStats& ff) {
    std::vector<double> d(n, 1.0);
    int iter = 0;
    for (; iter < kSinkhornIterations; ++iter) {
        check_stop();
        progress_add();
        double worst = 0, err_sum = 0, target_sum = 0, change = 0;
        std::vector<double> nd = d;
        for (size_t i = 0; i < n; ++i) {
            if (target[i] <= 0) continue;
            double s = 0;
            for (int64_t k = g.outer[i]; k < g.outer[i + 1]; ++k)
                if (!closed[size_t(k)]) s += double(g.value[k]) * d[size_t(g.inner[k])];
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
    progress_add(size_t(kSinkhornIterations - std::min(iter + 1, kSinkhornIterations)));
    for (size_t i = 0; i < n; ++i)
        for (int64_t k = g.outer[i]; k < g.outer[i + 1]; ++k)
            if (!closed[size_t(k)])
                g.value[k] = float(double(g.value[k]) * (d[i] * d[size_t(g.inner[k])]));
}

// Light a patch sends out lands somewhere at most once: row_i + back_i +
// escape_i <= 1 (energy conservation). Where the quadratures and the
// balancing leave more (a luminaire's closed-form entries summed over all its
// receivers, a row whose scale factor clamped), the row and its mirror are
// scaled back to it; the mirror only lowers the other rows. Rows within
// kConservationSlack of the bound (float rounding) are left as they are.
constexpr double kConservationSlack = 1e-5;

void bound_rows(const PatchMesh& m, const Rows& g, FormFactorStats& ff) {
    std::map<int, double> by_material;
    for (size_t i = 0; i < m.size(); ++i) {
        double s = 0;
        for (int64_t k = g.outer[i]; k < g.outer[i + 1]; ++k) s += g.value[k];
        const double limit = m.area[i] * std::max(0.0, ff.kept(i));
        if (!(s > limit + kConservationSlack * m.area[i])) continue;
        const double c = limit / s;
        for (int64_t k = g.outer[i]; k < g.outer[i + 1]; ++k) {
            g.value[k] = float(g.value[k] * c);
            if (size_t(g.inner[k]) != i) g.coeff(size_t(g.inner[k]), int(i)) = g.value[k];
        }
        ++ff.rows_over_one;
        ff.excess_area += s - limit;
        by_material[m.material[i]] += s - limit;
    }
    ff.excess_by_material.assign(by_material.begin(), by_material.end());
    std::sort(ff.excess_by_material.begin(), ff.excess_by_material.end(),
              [](const auto& a, const auto& b) { return a.second > b.second; });
}

}  // namespace

void balance_rows(const PatchMesh& m, const FormFactorOptions& opt, const RowKinds& kinds,
                  const std::vector<uint8_t>& computed, int rays_per_row, SpMat& G,
                  const std::vector<uint8_t>& closed, FormFactorStats& ff) {
    const size_t n = m.size();
    const Rows g{G.outerIndexPtr(), G.innerIndexPtr(), G.valuePtr()};
    // Progress in passes over the matrix: the Sinkhorn iterations (at most
    // kSinkhornIterations, the rest counted when it converges sooner) and the
    // five passes around them (closed sums, caps, the scaling, the bound).
    progress_begin("row balance", size_t(kSinkhornIterations) + 5, "passes");
    std::vector<double> closed_sum = closed_sums(g, n, closed);
    if (rescale_emitter_rows(m, opt, kinds, g, closed, ff)) closed_sum = closed_sums(g, n, closed);
    const std::vector<double> target = row_targets(m, computed, rays_per_row, closed_sum, ff);
    progress_add();
    cap_poor_rows(m, computed, target, closed_sum, g, closed, ff);
    progress_add();
    if (opt.balance) {
        sinkhorn(n, target, g, closed, ff);
        progress_add();  // its scaling of G
        // The scaling G <- D G D lifts a capped row by its neighbours' factors
        // d_j (up to 4): cap it again. Its mirror entries only lower the
        // neighbours' rows, by at most what the cap removes.
        cap_poor_rows(m, computed, target, closed_sum, g, closed, ff);
        progress_add();
    } else {
        progress_add(size_t(kSinkhornIterations) + 2);
    }
    bound_rows(m, g, ff);
    progress_add();
}

}  // namespace radsim::ff_detail
