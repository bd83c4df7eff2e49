#include "pipeline/stored_solution.h"

#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>

#include "core/sampling.h"
#include "core/sky.h"
#include "pipeline/bytes.h"
#include "pipeline/mesh_bytes.h"
#include "pipeline/reuse.h"

namespace radsim {

namespace {

const char kMagic[8] = {'R', 'S', 'S', 'O', 'L', '2', '\n', '\0'};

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
        mix_rgb(m.diffuse_transmittance);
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
    put_mesh(out, r.mesh);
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
    ByteReader rd{rest, 16};
    int64_t rays = 0;
    uint8_t flags = 0;
    rd.get(rays);
    rd.get(flags);
    PatchMesh m;
    if (!get_mesh(rd, m)) return false;
    RadiositySolution sol;
    rd.get_vector(sol.radiosity);
    rd.get_vector(sol.irradiance);
    uint64_t length = 0;
    const size_t before_length = rd.at;
    rd.get(length);
    // Whole, and the answer of the mesh's length (a file written by another build is refused).
    const size_t n = m.area.size();
    if (!rd.ok || rd.at != rest.size() || length != before_length || sol.radiosity.size() != n ||
        sol.irradiance.size() != n || rays <= 0)
        return false;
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
