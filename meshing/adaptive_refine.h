// Adaptive subdivision: split patches where the radiosity varies between
// neighbours (shadow edges, near lamps) and leave them coarse where the light
// is smooth (Cohen & Wallace 1993, ch. 8, "discontinuity-free" a posteriori
// refinement). Each region is an OpenMesh triangle mesh; a marked patch has
// its longest edge split at the midpoint, which splits the neighbour across
// that edge as well, so the mesh stays conforming.
#pragma once
#include <vector>

#include "core/patches.h"

namespace radsim {

struct RefineOptions {
    double threshold =
        0.2;              // relative luminance difference between neighbours that triggers a split
    double min_area = 0;  // m²: patches this small are never split
    double dark_fraction =
        1e-3;  // differences below this fraction of the brightest patch are ignored
};

struct RefineStats {
    size_t marked = 0, split_edges = 0, patches_before = 0, patches_after = 0;
};

PatchMesh refine_patches(const PatchMesh& mesh, const std::vector<Rgb>& radiosity,
                         const RefineOptions& opt, RefineStats* stats = nullptr);

}  // namespace radsim
