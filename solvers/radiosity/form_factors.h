// Form factors with visibility, estimated by Monte Carlo on the ray tracer.
//
// Patch-to-patch factors come from the chapter's hemisphere estimator:
// cosine-distributed rays from stratified points on patch i, F_ij ≈ N_ij/N_i
// (every ray informs a whole row; no 1/r² appears, so adjacent patches are
// safe). Pairs of an emitter and a non-emitter, which carry the direct light,
// use the accurate kernel instead: Lambert's closed-form point-to-polygon
// factor at stratified points of the receiver times a ray-cast visibility
// fraction. Reciprocity A_i F_ij = A_j F_ji holds by construction: what is
// stored is the symmetric G_ij = A_i F_ij. The Monte Carlo part of each row is
// then balanced (symmetric Sinkhorn scaling, G <- D G D) so that every row
// sums to its own measured fraction of rays that stay in the scene: exactly 1
// in a closed scene.
#pragma once
#include <Eigen/SparseCore>
#include <cstdint>
#include <vector>

#include "solvers/geometry/scene_geometry.h"

namespace radsim {

struct FormFactorOptions {
    int rays_per_patch = 0;  // 0: chosen from the patch count
    int emitter_points =
        0;  // receiver points per emitter pair (x4 for near pairs); 0: auto_emitter_points
    int visibility_rays =
        4;  // shadow rays per receiver point and emitter region (x2), or patch in a penumbra
    uint64_t seed = 1;
    bool balance = true;          // Sinkhorn row balancing of the Monte Carlo part
    bool accurate_direct = true;  // closed-form kernel for emitter pairs
    bool skip_visibility_if_convex = true;
    bool shaft_culling =
        true;  // no shadow rays where no surface enters a receiver's shaft to a luminaire
    bool skip_unlit = true;  // no rows for patches that no light reaches (see compute_form_factors)
    // Patches lit by light that is not a patch's (the luminaires' first shot):
    // where the rows' waves start besides the emitters. Empty: none.
    std::vector<uint8_t> lit;
    bool near_pairs = false;  // closed-form kernel for near and touching pairs too (near_pairs.h);
                              // off: measured no gain on the bundled scenes (bench switches)
    double near_reach = 2.0;  // how near: box grown by this many patch radii
    int near_points = 16;     // points on the smaller patch of a near pair
    double memory_limit = 0;  // bytes; 0: no limit
};

// Everything about the form factors but the matrix itself.
// Every field is kept in reuse.radsim (pipeline/reuse_file.cpp, which names
// them one by one): a field added here must be added there.
struct FormFactorStats {
    std::vector<double> escape;  // fraction of patch i's light that leaves the scene
    std::vector<double>
        back;  // fraction that hits the back of a one-sided surface (absorbed there)
    std::vector<double> row_sum;  // sum_j F_ij
    // Fraction of patch i's light that crosses clear glass (hemisphere_rows):
    // it lands both on the pane and beyond it, so the row holds that much
    // more than 1 - escape - back. Empty where nothing is glazed.
    std::vector<double> through;
    // What row i's factors hold of its light: 1 - escape - back + through.
    double kept(size_t i) const {
        return 1 - escape[i] - back[i] + (through.empty() ? 0.0 : through[i]);
    }
    // Where those back hits landed, for the orientation check (orientation.h):
    // row i's one-sided patches whose backs its rays hit, with the fraction of
    // its rays that did, back_hits[back_start[i] .. back_start[i+1]) (CSR,
    // sorted by patch; sum = back[i]). Sparse: empty rows where no ray hits a back.
    struct BackHit {
        int patch;
        float fraction;
    };
    std::vector<size_t> back_start;
    std::vector<BackHit> back_hits;
    size_t rays = 0;  // rays cast
    int rays_per_patch = 0;
    size_t skipped_rows = 0;     // rows of patches that neither reflect nor emit
    size_t unlit_rows = 0;       // rows not computed: reflecting patches that no light reaches
    size_t near_pairs = 0;       // pairs given the closed-form kernel by near_pairs.h
    size_t emitter_patches = 0;  // emitting patches
    int emitter_points = 0;      // receiver points of the direct pass (x4 near an emitter, /4 far)
    bool visibility_skipped = false;
    size_t shafts_tested =
        0;  // (receiver, luminaire) pairs of the direct pass tested by shaft culling
    size_t shafts_clear = 0;    // ... and found clear (no shadow rays cast)
    size_t shafts_blocked = 0;  // ... and found certainly blocked by one wall (no shadow rays)
    int balance_iterations = 0;
    double balance_error = 0;       // largest relative row-sum error after balancing
    double balance_mean_error = 0;  // sum_i |row_i - target_i| / sum_i target_i
    // Rows whose factors summed past conservation (row + back + escape > 1),
    // scaled back to it: how many, and sum_i A_i (row_i + back_i + escape_i - 1)
    // removed, m², in all and by material (largest first).
    size_t rows_over_one = 0;
    double excess_area = 0;
    std::vector<std::pair<int, double>> excess_by_material;
};

struct FormFactors : FormFactorStats {
    // Symmetric, G_ij = A_i F_ij = A_j F_ji.
    Eigen::SparseMatrix<float, Eigen::RowMajor, int> G;

    // Moves swap the matrix: Eigen 3.4's SparseMatrix has no move operations,
    // and the implicit ones would copy it (twice the memory at the peak).
    FormFactors() = default;
    FormFactors(FormFactors&& o) noexcept : FormFactorStats(std::move(o)) { G.swap(o.G); }
    FormFactors& operator=(FormFactors&& o) noexcept {
        FormFactorStats::operator=(std::move(o));
        G.swap(o.G);
        return *this;
    }
    // A copy, never implicit (the reuse cache's, pipeline/reuse.h).
    FormFactors copy() const {
        FormFactors f;
        static_cast<FormFactorStats&>(f) = *this;
        f.G = G;
        return f;
    }
};

int default_rays_per_patch(size_t patches);
// Receiver points of the direct pass for a scene with this many emitting
// patches: the closed forms cost points x emitter patches per receiver, and
// are cheap beside the rays where the luminaires are few patches, dear where
// one luminaire is hundreds (a luminous ceiling). A power of two from 16 to
// 256, about 8192 / emitting patches (docs/performance.md).
int auto_emitter_points(size_t emitting_patches);
// Bytes the matrix may need at most, for the check before anything is
// allocated: its assembly, the closed-form entries to `emitter_patches`
// emitting patches, and with `krylov` the BiCGSTAB solve's own copy.
double estimate_form_factor_bytes(size_t patches, int rays_per_patch, size_t emitter_patches = 0,
                                  bool krylov = false);

FormFactors compute_form_factors(const SceneGeometry& geo, const FormFactorOptions& opt);

}  // namespace radsim
