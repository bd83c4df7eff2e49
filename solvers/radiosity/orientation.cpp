#include "solvers/radiosity/orientation.h"

#include <algorithm>
#include <map>

namespace radsim {

namespace {

double grey(const Rgb& c) { return (c.r + c.g + c.b) / 3; }

}  // namespace

BackLight back_light(const PatchMesh& mesh, const FormFactorStats& ff, const std::vector<Rgb>& B,
                     const std::vector<Rgb>& H) {
    const size_t n = mesh.size();
    BackLight out;
    out.back_W.assign(n, 0.0);
    out.front_W.assign(n, 0.0);
    for (size_t j = 0; j < n; ++j) out.front_W[j] = mesh.area[j] * grey(H[j]);
    if (ff.back_start.size() != n + 1) return out;
    for (size_t i = 0; i < n; ++i) {
        const double sent = mesh.area[i] * grey(B[i]);
        for (size_t k = ff.back_start[i]; k < ff.back_start[i + 1]; ++k)
            out.back_W[size_t(ff.back_hits[k].patch)] += sent * double(ff.back_hits[k].fraction);
    }
    return out;
}

size_t Orientation::suspects() const {
    size_t k = 0;
    for (auto& m : materials) k += m.suspect;
    for (auto& e : emitters) k += e.suspect;
    return k;
}

Orientation check_orientation(const PatchMesh& mesh, const FormFactorStats& ff,
                              const RadiositySolution& solution) {
    Orientation out;
    const size_t n = mesh.size();
    if (ff.back_start.size() != n + 1 || solution.radiosity.size() != n) return out;
    const BackLight light = back_light(mesh, ff, solution.radiosity, solution.irradiance);
    std::vector<uint8_t> emits_material;
    for (size_t i = 0; i < n; ++i) {
        const double e = mesh.area[i] * grey(mesh.exitance[i]);
        out.emitted_W += e;
        const size_t mat = size_t(mesh.material[i]);
        if (emits_material.size() <= mat) emits_material.resize(mat + 1, 0);
        if (e > 0) emits_material[mat] = 1;
    }
    if (out.emitted_W <= 0) return out;

    // Receivers, by material and by region.
    struct Sum {
        double back = 0, front = 0, area = 0, sent = 0, sent_back = 0;
    };
    std::map<int, Sum> by_material, by_region;
    std::map<int, int> region_material;
    for (size_t i = 0; i < n; ++i) {
        const double e = mesh.area[i] * grey(mesh.exitance[i]);
        Sum& m = by_material[mesh.material[i]];
        m.back += light.back_W[i];
        m.front += light.front_W[i];
        m.sent += e;
        m.sent_back += e * ff.back[i];
        Sum& r = by_region[mesh.region[i]];
        r.back += light.back_W[i];
        r.front += light.front_W[i];
        r.area += mesh.area[i];
        region_material[mesh.region[i]] = mesh.material[i];
    }
    for (auto& [mat, s] : by_material) {
        if (emits_material[size_t(mat)]) {
            EmitterOrientation e;
            e.material = mat;
            e.emitted_W = s.sent;
            e.back_W = s.sent_back;
            e.back_share = s.sent > 0 ? s.sent_back / s.sent : 0;
            e.suspect = e.back_share > kSuspectShare;
            if (e.back_share >= kListShare) out.emitters.push_back(e);
            continue;
        }
        const double received = s.back + s.front;
        if (received <= 0) continue;
        MaterialOrientation m;
        m.material = mat;
        m.back_W = s.back;
        m.front_W = s.front;
        m.back_share = s.back / received;
        m.suspect = m.back_share > kSuspectShare && m.back_W >= kSuspectPower * out.emitted_W;
        if (m.back_share < kListShare || m.back_W < kListPower * out.emitted_W) continue;
        for (auto& [reg, r] : by_region)
            if (region_material[reg] == mat && r.back > kSuspectShare * (r.back + r.front)) {
                ++m.regions;
                m.area_m2 += r.area;
            }
        out.materials.push_back(m);
    }
    std::sort(out.materials.begin(), out.materials.end(),
              [](auto& a, auto& b) { return a.back_W > b.back_W; });
    std::sort(out.emitters.begin(), out.emitters.end(),
              [](auto& a, auto& b) { return a.back_share > b.back_share; });
    return out;
}

}  // namespace radsim
