#include "pipeline/stored_solution.h"

#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>

#include "core/sampling.h"
#include "core/sky.h"
#include "pipeline/bytes.h"
#include "pipeline/reuse.h"

namespace radsim {

namespace {

const char kMagic[8] = {'R', 'S', 'S', 'O', 'L', '1', '\n', '\0'};

template <class T>
void put_vector(std::string& out, const std::vector<T>& v) {
    put_bytes(out, uint64_t(v.size()));
    if (!v.empty()) out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

// Reads from a whole file's bytes, every length checked against what is left.
struct Reader {
    const std::string& s;
    size_t at = 0;
    bool ok = true;
    template <class T>
    void get(T& v) {
        if (!ok || s.size() - at < sizeof v) {
            ok = false;
            return;
        }
        std::memcpy(&v, s.data() + at, sizeof v);
        at += sizeof v;
    }
    template <class T>
    void get_vector(std::vector<T>& v) {
        uint64_t n = 0;
        get(n);
        if (!ok || n > (s.size() - at) / sizeof(T)) {
            ok = false;
            return;
        }
        v.resize(size_t(n));
        if (n) std::memcpy(v.data(), s.data() + at, size_t(n) * sizeof(T));
        at += size_t(n) * sizeof(T);
    }
};

}  // namespace

uint64_t solution_key(const Scene& scene, const Settings& s) {
    uint64_t h = mix64(mesh_key(scene, s) ^ 0x736f6c7574696f6eull);  // "solution"
    auto mix = [&h](uint64_t v) { h = mix64(h ^ mix64(v + 0x9e3779b97f4a7c15ull)); };
    auto mix_rgb = [&mix](const Rgb& c) {
        mix(double_bits(c.r));
        mix(double_bits(c.g));
        mix(double_bits(c.b));
    };
    for (const Material& m : scene.materials) {
        mix_rgb(m.reflectance);
        mix_rgb(m.exitance);
    }
    mix(luminaires_fingerprint(scene.luminaires));
    if (scene.sky) {
        const SkySettings& k = *scene.sky;
        mix(std::hash<std::string>{}(k.type));
        mix(uint64_t(k.general_type));
        mix(double_bits(k.diffuse_horizontal_lux));
        mix(double_bits(k.ground_reflectance));
        mix(double_bits(k.direct_normal_lux));
        mix(k.has_sun);
        mix(double_bits(k.sun.altitude_deg));
        mix(double_bits(k.sun.azimuth_deg));
        mix(double_bits(k.site.north_deg));
    }
    mix(uint64_t(s.solver));
    mix(double_bits(s.tolerance));
    mix(uint64_t(int64_t(s.max_iterations)));
    mix(s.seed);
    mix(uint64_t(int64_t(s.rays_per_patch)));
    mix(uint64_t(int64_t(s.refine_passes)));
    mix(double_bits(s.refine_threshold));
    mix(uint64_t(s.hierarchical) | uint64_t(s.matrix_free) << 1 | uint64_t(s.fix_orientation) << 2);
    return h;
}

std::string stored_solution_data(uint64_t key, const RunResult& r) {
    std::string out(kMagic, 8);
    put_bytes(out, key);
    put_bytes(out, int64_t(r.ff.rays_per_patch));
    put_bytes(out, uint8_t(uint8_t(r.matrix_free) | uint8_t(r.hierarchical) << 1));
    const PatchMesh& m = r.mesh;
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
    put_vector(out, r.solution.radiosity);
    put_vector(out, r.solution.irradiance);
    put_bytes(out, uint64_t(out.size()));  // the file's length so far: a truncated file is refused
    return out;
}

bool read_stored_solution(const std::string& path, uint64_t key, RunResult& r) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::ostringstream ss;
    ss << in.rdbuf();
    const std::string rest = ss.str();
    uint64_t stored_key = 0;
    if (rest.size() < 16 || std::memcmp(rest.data(), kMagic, 8) != 0) return false;
    std::memcpy(&stored_key, rest.data() + 8, 8);
    if (stored_key != key) return false;
    Reader rd{rest, 16};
    int64_t rays = 0;
    uint8_t flags = 0;
    rd.get(rays);
    rd.get(flags);
    PatchMesh m;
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
    rd.get_vector(m.material);
    rd.get_vector(m.region);
    rd.get_vector(m.twin);
    rd.get_vector(m.is_twin);
    rd.get_vector(m.geom_patch);
    uint64_t regions = 0;
    rd.get(regions);
    if (!rd.ok || regions > rest.size()) return false;
    m.region_rings.resize(size_t(regions));
    for (auto& rings : m.region_rings) {
        uint64_t n = 0;
        rd.get(n);
        if (!rd.ok || n > rest.size()) return false;
        rings.resize(size_t(n));
        for (auto& ring : rings) rd.get_vector(ring);
    }
    RadiositySolution sol;
    rd.get_vector(sol.radiosity);
    rd.get_vector(sol.irradiance);
    uint64_t length = 0;
    const size_t before_length = rd.at;
    rd.get(length);
    // Whole, and every array of the patches' length (a file written by another build is refused).
    const size_t n = m.area.size();
    if (!rd.ok || rd.at != rest.size() || length != before_length || m.tri.size() != 3 * n ||
        m.centroid.size() != n || m.normal.size() != n || m.reflectance.size() != n ||
        m.exitance.size() != n || (!m.transmittance.empty() && m.transmittance.size() != n) ||
        m.material.size() != n || m.region.size() != n || m.twin.size() != n ||
        m.is_twin.size() != n || sol.radiosity.size() != n || sol.irradiance.size() != n ||
        rays <= 0)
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
    r.mesh = std::move(m);
    r.geometry = std::make_unique<SceneGeometry>(r.mesh);
    r.solution = std::move(sol);
    r.solution.converged = true;
    r.ff.rays_per_patch = int(rays);
    r.matrix_free = flags & 1;
    r.hierarchical = flags & 2;
    return true;
}

}  // namespace radsim
