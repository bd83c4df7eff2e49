// The stages of compute_form_factors (form_factors.cpp), one file each:
//   1. direct_pass.cpp      closed-form entries of (receiver, emitter) pairs
//   2. hemisphere_rows.cpp  hemisphere rows in waves outwards from the light
//   3. near_pairs.cpp       closed-form entries of near and touching pairs (optional)
//   4. assembly.cpp         the symmetric matrix G in compressed rows
//   5. row_balance.cpp      rows balanced to the fraction of their rays that stayed in the scene
// Internal to solvers/radiosity/.
#pragma once
#include <Eigen/SparseCore>
#include <atomic>
#include <cstdint>
#include <vector>

#include "solvers/radiosity/form_factors.h"

namespace radsim::ff_detail {

using SpMat = Eigen::SparseMatrix<float, Eigen::RowMajor, int>;

// A closed-form entry of G: G_{row,col} = val.
struct Entry {
    int col;
    double val;
};

// One column of a hemisphere row: how many of the row's rays hit patch `col`.
struct Hits {
    int col;
    uint32_t count;
};

// Which rows take part and which pairs get a closed-form kernel.
struct RowKinds {
    std::vector<uint8_t> emitter;  // the patch emits
    std::vector<uint8_t> skip;     // neither reflects nor emits: no row
    std::vector<int> emitters;     // the emitting patches, in order
    bool accurate_direct = true;
    // Near and touching pairs (near_pairs.h), sorted per row, other than the
    // emitter pairs; empty when the near-pair kernel is off.
    std::vector<std::vector<int>> near;

    bool accurate(size_t i, size_t j) const { return accurate_direct && emitter[i] != emitter[j]; }
    bool is_near(size_t i, int j) const;
};
RowKinds classify_rows(const SceneGeometry& geo, const FormFactorOptions& opt, FormFactorStats& ff);

// 1. Closed-form entries of (non-emitter, emitter) pairs: at stratified points
//    of each receiver, the factor to every emitter patch times its visible
//    fraction (direct_light.h); G_re = A_r mean_k F_k V_k.
std::vector<std::vector<Entry>> direct_pass(const SceneGeometry& geo, const FormFactorOptions& opt,
                                            const RowKinds& kinds, FormFactorStats& ff,
                                            std::atomic<size_t>& rays);

// 2. The rows of hit counts, and which rows were computed.
struct HemisphereRows {
    std::vector<std::vector<Hits>> rows;       // sorted by column; closed-form pairs left out
    std::vector<std::vector<Hits>> back_rows;  // the one-sided patches whose backs row i hit
    std::vector<uint8_t> computed;
};
HemisphereRows hemisphere_rows(const SceneGeometry& geo, const FormFactorOptions& opt,
                               const RowKinds& kinds, int rays_per_row,
                               const std::vector<std::vector<Entry>>& direct, FormFactorStats& ff,
                               std::atomic<size_t>& rays);

// 3. The near pairs' factors, once per pair where both rows take part, into
//    `entries` (row i < j).
void near_pair_entries(const SceneGeometry& geo, const FormFactorOptions& opt,
                       const RowKinds& kinds, const std::vector<uint8_t>& computed,
                       std::vector<std::vector<Entry>>& entries, FormFactorStats& ff,
                       std::atomic<size_t>& rays);

// 4. G from the rows and the closed-form entries (consumed), symmetric, columns
//    in order; `closed` flags the closed-form nonzeros, which balancing leaves alone.
void assemble(const PatchMesh& m, int rays_per_row, std::vector<std::vector<Hits>>& rows,
              const std::vector<uint8_t>& computed, std::vector<std::vector<Entry>>& entries,
              SpMat& G, std::vector<uint8_t>& closed);

// 5. Balancing of the Monte Carlo entries (and the caps and rescaling it needs).
void balance_rows(const PatchMesh& m, const FormFactorOptions& opt, const RowKinds& kinds,
                  const std::vector<uint8_t>& computed, int rays_per_row, SpMat& G,
                  const std::vector<uint8_t>& closed, FormFactorStats& ff);

}  // namespace radsim::ff_detail
