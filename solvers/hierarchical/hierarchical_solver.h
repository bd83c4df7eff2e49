// Hierarchical radiosity with clustering (Hanrahan, Salzman & Aupperle 1991;
// Smits, Arvo & Greenberg 1994; Cohen & Wallace 1993, ch. 7): the patches of
// a coarse mesh are the input elements, every one first gathers from the
// root cluster, and the refinement oracle splits each link — its source
// (a cluster into its children, a surface into four) or its receiver —
// until the error it puts into the receiver's radiosity is below the
// tolerance. Jacobi sweeps over the links with push-pull solve the system
// on the hierarchy; refine and solve alternate until no link is refined.
// The leaves are then the patch mesh that the sensors, the images and the
// writers read, like a uniform mesh's patches.
// Luminaires and the sky light the nodes directly (their first shot, node
// by node): a leaf reflects rho H_direct as if it emitted it, and a leaf
// whose direct light varies across it beyond the tolerance is split.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/patches.h"
#include "core/sky.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/lights/point_lights.h"
#include "solvers/radiosity/radiosity_solver.h"

namespace radsim {

struct HierarchicalOptions {
    // The oracle's target: a link is split while the error it puts into the
    // receiver's radiosity is above tolerance x (the receiver's radiosity +
    // floor_fraction x the scene's mean radiosity).
    double tolerance = 1e-2;
    double floor_fraction = 0.05;
    uint64_t seed = 1;
    int max_level = 6;    // an input element is split at most this many times (4^6 leaves)
    double min_area = 0;  // m²; 0: 1e-12 of the scene's diagonal squared (an edge of 1e-6 of it)
    // m²; 0: none. A receiver this small is split no further, for any
    // reason (its links' source is split instead, or the link kept): the
    // resolution at which a uniform mesh's patches already give the sensors
    // their answer (pipeline.h, kEdgesPerFreePath).
    double resolution_area = 0;
    int max_passes = 12;         // refine-and-solve passes
    double solve_tolerance = 0;  // Jacobi's relative change; 0: tolerance / 20
    int max_sweeps = 500;
    // Off: every input element first links to every other one, O(n²) (the
    // reference the clusters are tested against).
    bool clustering = true;
    // Cosine-distributed rays per leaf that measure the share of its
    // hemisphere that sees a surface's front (its row sum in truth: 1 in a
    // closed scene) and the share that leaves the scene (the energy
    // balance's escape). 0: off (the escape from 16 rays per input element).
    int coverage_rays = 64;
    // Scale each leaf's gathered light by its measured row sum over its
    // links' (row normalisation; hierarchical_solver.cpp). Off: the sums
    // are measured only (HierarchicalStats::rows_conserved_share).
    bool normalise_rows = true;
    // Bytes the nodes and links may take; refinement stops with a
    // LimitError beyond it (0: no limit).
    double memory_limit = 0;
    // The luminaires (on the input elements' geometry) and the sky, or null.
    // Glazing is not crossed by the links: a glazed scene is for the uniform mesh.
    const PointLights* lights = nullptr;
    const Sky* sky = nullptr;
};

struct HierarchicalStats {
    size_t input_elements = 0, clusters = 0, nodes = 0, leaves = 0;
    size_t links = 0, cluster_links = 0, partial_links = 0;
    size_t shadow_refinements = 0;  // links split because their visibility was partial
    size_t culled_links = 0;  // links dropped as behind one planar surface or out of a closed room
    size_t direct_refinements = 0;  // leaves split because their direct light varied across them
    size_t links_estimated = 0;     // over all passes, refinements included
    uint64_t rays = 0;
    int passes = 0, sweeps = 0;
    bool refinement_done = true;  // false: max_passes ended it while links were still splitting
    double resolution_area = 0;   // HierarchicalOptions::resolution_area
    double link_bytes = 0;        // memory of the links at the end
    double link_seconds = 0, solve_seconds = 0;  // refinement (links), Jacobi sweeps
    // Each leaf's factors to everything (its own links and its ancestors'):
    // 1 in a closed scene; the spread measures the links' error.
    double row_sum_min = 0, row_sum_max = 0, row_sum_mean = 0;  // mean: area-weighted
    size_t rows_over_one = 0;  // leaves whose factors sum above 1 + tolerance
    // The links' row sums against the rays' coverage (coverage_rays): the
    // area share of the leaves whose sum is within 2% of it, and the
    // area-weighted 1st and 99th percentiles of coverage / sum.
    double rows_conserved_share = 0, row_scale_p01 = 1, row_scale_p99 = 1;
    double back_W = 0;  // light that the leaves send into back faces (by the coverage rays)
    double coverage_seconds = 0;
};

struct HierarchicalResult {
    PatchMesh leaves;  // the leaf elements as patches
    RadiositySolution solution;
    EnergyBalance energy;
    HierarchicalStats stats;
    // With luminaires or a sky: each leaf's direct irradiance on its front
    // (W/m²; solution.irradiance is what the links brought, without it) and
    // the first shot's totals as LuminaireShot holds them (front, back and
    // for the sky its sun; the caller sets the luminaires' emitted and
    // escaped flux, which only it knows). energy.emitted counts
    // rho H_direct as emission.
    LuminaireShot luminaires, sky;
};

// `coarse` is the geometry of the input elements (their patch mesh and its tracer).
HierarchicalResult solve_hierarchical(const SceneGeometry& coarse, const HierarchicalOptions& opt);

}  // namespace radsim
