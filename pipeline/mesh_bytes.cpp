#include "pipeline/mesh_bytes.h"

namespace radsim {

void put_mesh(std::string& out, const PatchMesh& m) {
    put_vector(out, m.positions);
    put_vector(out, m.vertex_patch_offsets);
    put_vector(out, m.vertex_patches);
    put_vector(out, m.tri);
    put_vector(out, m.centroid);
    put_vector(out, m.normal);
    put_vector(out, m.area);
    put_vector(out, m.reflectance);
    put_vector(out, m.exitance);
    put_vector(out, m.transmittance);
    put_vector(out, m.diffuse_transmittance);
    put_vector(out, m.material);
    put_vector(out, m.region);
    put_vector(out, m.twin);
    put_vector(out, m.is_twin);
    put_vector(out, m.geom_patch);
    put_bytes(out, uint64_t(m.region_rings.size()));
    for (const auto& rings : m.region_rings) {
        put_bytes(out, uint64_t(rings.size()));
        for (const auto& ring : rings) put_vector(out, ring);
    }
}

bool get_mesh(ByteReader& rd, PatchMesh& m) {
    rd.get_vector(m.positions);
    rd.get_vector(m.vertex_patch_offsets);
    rd.get_vector(m.vertex_patches);
    rd.get_vector(m.tri);
    rd.get_vector(m.centroid);
    rd.get_vector(m.normal);
    rd.get_vector(m.area);
    rd.get_vector(m.reflectance);
    rd.get_vector(m.exitance);
    rd.get_vector(m.transmittance);
    rd.get_vector(m.diffuse_transmittance);
    rd.get_vector(m.material);
    rd.get_vector(m.region);
    rd.get_vector(m.twin);
    rd.get_vector(m.is_twin);
    rd.get_vector(m.geom_patch);
    uint64_t regions = 0;
    rd.get(regions);
    if (!rd.ok || regions > rd.s.size()) return false;
    m.region_rings.resize(size_t(regions));
    for (auto& rings : m.region_rings) {
        uint64_t n = 0;
        rd.get(n);
        if (!rd.ok || n > rd.s.size()) return false;
        rings.resize(size_t(n));
        for (auto& ring : rings) rd.get_vector(ring);
    }
    const size_t n = m.area.size();
    if (!rd.ok || m.tri.size() != 3 * n || m.centroid.size() != n || m.normal.size() != n ||
        m.reflectance.size() != n || m.exitance.size() != n ||
        (!m.transmittance.empty() && m.transmittance.size() != n) ||
        (!m.diffuse_transmittance.empty() && m.diffuse_transmittance.size() != n) ||
        m.material.size() != n || m.region.size() != n || m.twin.size() != n ||
        m.is_twin.size() != n)
        return false;
    for (uint32_t v : m.tri)
        if (v >= m.positions.size()) return false;
    for (uint32_t p : m.geom_patch)
        if (p >= n) return false;
    for (int t : m.twin)
        if (t < -1 || t >= int(n)) return false;
    for (int mat : m.material)
        if (mat < 0) return false;
    if (m.vertex_patch_offsets.size() != m.positions.size() + 1 ||
        m.vertex_patch_offsets.back() != m.vertex_patches.size())
        return false;
    for (uint32_t p : m.vertex_patches)
        if (p >= n) return false;
    return true;
}

}  // namespace radsim
