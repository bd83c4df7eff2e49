#include "pipeline/reuse.h"

#include <cstring>

#include "core/sampling.h"

namespace radsim {

namespace {

struct Hash {
    uint64_t h = 0x7265757365ull;  // "reuse"
    void add(uint64_t v) { h = mix64(h ^ mix64(v + 0x9e3779b97f4a7c15ull)); }
    void add(double v) {
        uint64_t b;
        std::memcpy(&b, &v, 8);
        add(b);
    }
    void add(const Vec3& v) {
        add(v.x);
        add(v.y);
        add(v.z);
    }
    void add(const Rgb& c) {
        add(c.r);
        add(c.g);
        add(c.b);
    }
    uint64_t value() const { return h ? h : 1; }
};

}  // namespace

uint64_t mesh_key(const Scene& scene, const Settings& settings) {
    Hash k;
    k.add(uint64_t(scene.polygons.size()));
    for (const InputPolygon& p : scene.polygons) {
        k.add(uint64_t(p.material) << 32 | uint64_t(p.vertices.size()));
        for (const Vec3& v : p.vertices) k.add(v);
    }
    k.add(uint64_t(scene.materials.size()));
    for (const Material& m : scene.materials) {
        // Whether a material diffuses: the mesh holds a transmittance per patch
        // then (its value is refreshed, as the reflectance is).
        k.add(uint64_t(m.two_sided) | uint64_t(m.diffuses()) << 1);
        k.add(m.transmittance);
    }
    k.add(settings.max_patch_area_given ? settings.max_patch_area : 0.0);
    return k.value();
}

uint64_t form_factor_key(uint64_t mesh_key, const PatchMesh& mesh, const FormFactorOptions& fo) {
    Hash k;
    k.add(mesh_key);
    k.add(uint64_t(int64_t(fo.rays_per_patch)));
    k.add(uint64_t(int64_t(fo.emitter_points)));
    k.add(uint64_t(int64_t(fo.visibility_rays)));
    k.add(fo.seed);
    k.add(uint64_t(fo.balance) | uint64_t(fo.accurate_direct) << 1 |
          uint64_t(fo.skip_visibility_if_convex) << 2 | uint64_t(fo.shaft_culling) << 3 |
          uint64_t(fo.skip_unlit) << 4 | uint64_t(fo.near_pairs) << 5);
    k.add(fo.near_reach);
    k.add(uint64_t(int64_t(fo.near_points)));
    // Per patch: emits, reflects, lit by a luminaire or the sky (64 to a word).
    uint64_t word = 0;
    for (size_t i = 0; i < mesh.size(); ++i) {
        const uint64_t flags = uint64_t(!mesh.exitance[i].is_zero()) |
                               uint64_t(!mesh.reflectance[i].is_zero() || mesh.diffuses(i)) << 1 |
                               uint64_t(!fo.lit.empty() && fo.lit[i]) << 2;
        word = word << 3 | flags;
        if (i % 21 == 20) {
            k.add(word);
            word = 0;
        }
    }
    k.add(word);
    return k.value();
}

void refresh_materials(const Scene& scene, PatchMesh& mesh) {
    for (size_t i = 0; i < mesh.size(); ++i) {
        const Material& m = scene.materials[size_t(mesh.material[i])];
        mesh.reflectance[i] = m.reflectance;
        mesh.exitance[i] = m.exitance;
        if (mesh.diffusing()) mesh.diffuse_transmittance[i] = m.diffuse_transmittance;
    }
}

}  // namespace radsim
