#include "core/patches.h"

namespace radsim {

double PatchMesh::total_area() const {
    double a = 0;
    for (size_t i = 0; i < area.size(); ++i) a += area[i];
    return a;
}

void PatchMesh::build_vertex_adjacency() {
    vertex_patch_offsets.assign(positions.size() + 1, 0);
    for (uint32_t v : tri) vertex_patch_offsets[v + 1]++;
    for (size_t v = 0; v < positions.size(); ++v)
        vertex_patch_offsets[v + 1] += vertex_patch_offsets[v];
    vertex_patches.assign(tri.size(), 0);
    std::vector<uint32_t> fill(vertex_patch_offsets.begin(), vertex_patch_offsets.end() - 1);
    for (size_t i = 0; i < tri.size(); ++i) vertex_patches[fill[tri[i]]++] = uint32_t(i / 3);
}

}  // namespace radsim
