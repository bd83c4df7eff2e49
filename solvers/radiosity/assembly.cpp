// Stage 4 of the form factors (form_factor_stages.h): the symmetric matrix
// G_ij = A_i F_ij from both rows' estimates and the closed-form entries.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>
#include <string>

#include "core/error.h"
#include "core/progress.h"
#include "solvers/radiosity/form_factor_stages.h"

namespace radsim::ff_detail {

// Assembly straight into compressed rows of floats: no triplets and no
//    double copy (the peak is the hit lists, 8 bytes per entry, plus the
//    matrix, 8 per nonzero, plus a flag byte). Symmetrised with
//    inverse-variance weights: the estimate of G_ij from row i has variance
//    ~ A_i G_ij / R, so G_ij = (A_j M_ij + A_i M_ji)/(A_i + A_j) with
//    M_ij = A_i N_ij / R: a small patch's own rays decide its factors. The
//    closed-form entries (acc) go in too, flagged: balancing leaves them alone.
void assemble(const PatchMesh& m, int rays_per_row, std::vector<std::vector<Hits>>& rows,
              const std::vector<uint8_t>& computed, std::vector<std::vector<Entry>>& entries,
              SpMat& G, std::vector<uint8_t>& closed) {
    const size_t n = m.size();
    const int R = rays_per_row;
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
    // Three passes over the rows (count, fill, sort), each row one unit of each.
    progress_begin("assembly", 3 * n, "rows");
    std::vector<int64_t> start(n + 1, 0);
    for (size_t i = 0; i < n; ++i) {
        if (i % 1024 == 0) progress_add(std::min<size_t>(1024, n - i));
        for (const Hits& h : rows[i])
            if (size_t(h.col) > i || !mirrored(i, h.col)) {
                ++start[i + 1];
                ++start[size_t(h.col) + 1];
            }
        for (const Entry& e : entries[i]) {
            ++start[i + 1];
            ++start[size_t(e.col) + 1];
        }
    }
    for (size_t i = 0; i < n; ++i) start[i + 1] += start[i];
    if (start[n] > int64_t(std::numeric_limits<int>::max()))
        throw LimitError("the form-factor matrix has " + std::to_string(start[n]) +
                         " nonzeros, more than a 32-bit index holds: raise --max-patch-area");
    G = SpMat(static_cast<int>(n), static_cast<int>(n));
    G.resizeNonZeros(Eigen::Index(start[n]));
    int* outer = G.outerIndexPtr();
    int* inner = G.innerIndexPtr();
    float* value = G.valuePtr();
    closed.assign(static_cast<size_t>(start[n]), uint8_t(0));
    {
        std::vector<int64_t> cursor(start.begin(), start.end() - 1);
        auto put = [&](size_t r, int c, float v, uint8_t f) {
            int64_t k = cursor[r]++;
            inner[k] = c;
            value[k] = v;
            closed[size_t(k)] = f;
        };
        for (size_t i = 0; i < n; ++i) {
            if (i % 1024 == 0) progress_add(std::min<size_t>(1024, n - i));
            for (const Hits& h : rows[i]) {
                double v = weighted(i, h);
                if (size_t(h.col) < i && mirrored(i, h.col)) continue;  // stored from row h.col
                if (size_t(h.col) > i && mirrored(i, h.col)) {
                    const auto& r = rows[size_t(h.col)];
                    auto it = std::lower_bound(
                        r.begin(), r.end(), Hits{int(i), 0},
                        [](const Hits& a, const Hits& b) { return a.col < b.col; });
                    v += weighted(size_t(h.col), *it);
                }
                put(i, h.col, float(v), 0);
                put(size_t(h.col), int(i), float(v), 0);
            }
            for (const Entry& e : entries[i]) {
                put(i, e.col, float(e.val), 1);
                put(size_t(e.col), int(i), float(e.val), 1);
            }
        }
        for (size_t i = 0; i <= n; ++i) outer[i] = int(start[i]);
    }
    std::vector<std::vector<Hits>>().swap(rows);
    std::vector<std::vector<Entry>>().swap(entries);
    // Columns in order within each row (a closed-form entry never shares a
    // column with a Monte Carlo one: the rows above left those pairs out).
    tbb::parallel_for(size_t(0), n, [&](size_t i) {
        struct E3 {
            int c;
            float v;
            uint8_t f;
        };
        std::vector<E3> row;
        for (int64_t k = start[i]; k < start[i + 1]; ++k)
            row.push_back({inner[k], value[k], closed[size_t(k)]});
        std::sort(row.begin(), row.end(), [](const E3& a, const E3& b) { return a.c < b.c; });
        for (size_t q = 0; q < row.size(); ++q) {
            int64_t k = start[i] + int64_t(q);
            inner[k] = row[q].c;
            value[k] = row[q].v;
            closed[size_t(k)] = row[q].f;
        }
        progress_add();
    });
}

}  // namespace radsim::ff_detail
