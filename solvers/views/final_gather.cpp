#include "solvers/views/final_gather.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "core/photometry.h"
#include "core/sampling.h"
#include "solvers/lights/next_event.h"
#include "solvers/lights/sky_light.h"

namespace radsim {

std::vector<Rgb> vertex_radiosity(const PatchMesh& m, const std::vector<Rgb>& B) {
    std::vector<Rgb> vb(m.positions.size(), Rgb(0.0));
    std::vector<double> wsum(m.positions.size(), 0.0);
    if (m.vertex_patch_offsets.size() == m.positions.size() + 1) {
        for (size_t v = 0; v < m.positions.size(); ++v)
            for (uint32_t k = m.vertex_patch_offsets[v]; k < m.vertex_patch_offsets[v + 1]; ++k) {
                uint32_t p = m.vertex_patches[k];
                vb[v] += B[p] * m.area[p];
                wsum[v] += m.area[p];
            }
    } else {  // adjacency not built: the same sums, scattered from the triangles
        for (size_t p = 0; p < m.size(); ++p)
            for (int k = 0; k < 3; ++k) {
                uint32_t v = m.tri[3 * p + size_t(k)];
                vb[v] += B[p] * m.area[p];
                wsum[v] += m.area[p];
            }
    }
    for (size_t v = 0; v < vb.size(); ++v)
        if (wsum[v] > 0) vb[v] = vb[v] / wsum[v];
    return vb;
}

namespace {

// B at a hit, linear across the patch. Embree's (u, v) weight vertices 1 and 2
// of the geometry triangle, i.e. of the front patch geom_patch[prim]; a twin
// has its own vertex copies in another order, matched here by position.
Rgb interpolate(const PatchMesh& m, const std::vector<Rgb>& vb, const std::vector<Rgb>& B,
                const Hit& h, int id) {
    const uint32_t gp = m.geom_patch[size_t(h.prim)];
    const double w[3] = {1 - h.u - h.v, h.u, h.v};
    if (uint32_t(id) == gp)
        return vb[m.tri[3 * gp]] * w[0] + vb[m.tri[3 * gp + 1]] * w[1] +
               vb[m.tri[3 * gp + 2]] * w[2];
    Rgb out(0.0);
    for (int k = 0; k < 3; ++k) {
        int match = -1;
        for (int j = 0; j < 3; ++j)
            if (m.vertex(uint32_t(id), k) == m.vertex(gp, j)) match = j;
        if (match < 0) return B[size_t(id)];  // not a copy of the front triangle: flat
        out += vb[m.tri[3 * size_t(id) + size_t(k)]] * w[match];
    }
    return out;
}

}  // namespace

Image render_gather(const SceneGeometry& geo, const Camera& cam, const std::vector<Rgb>& B,
                    const RenderOptions& opt, bool per_pixel_gather, RenderStats* stats,
                    Image* variance) {
    const PatchMesh& m = geo.mesh();
    if (B.size() != m.size())
        throw std::invalid_argument("render_gather: " + std::to_string(B.size()) +
                                    " radiosities for " + std::to_string(m.size()) + " patches");

    if (!per_pixel_gather) {
        const std::vector<Rgb> vb = vertex_radiosity(m, B);
        auto preview = [&](const Ray& r, Rng&, size_t& rays) -> Rgb {
            Hit h;
            Rgb L(0.0), w(1.0);  // through clear glass: each pane's B, and what lies beyond
            int id = geo.trace_glazed(r, &h, w, [&](int g, const Hit& hg, const Rgb& wg) {
                L += wg * interpolate(m, vb, B, hg, g) * kInvPi;
                ++rays;
            });
            ++rays;
            if (id == SceneGeometry::kMiss && opt.sky) return L + w * opt.sky->radiance(r.dir);
            if (id < 0) return L;
            return L + w * interpolate(m, vb, B, h, id) * kInvPi;
        };
        return render_detail::render_image(cam, opt, preview, stats, variance);
    }

    // The reflected part of B: emission is counted by the direct term instead.
    std::vector<Rgb> reflected(m.size());
    for (size_t j = 0; j < m.size(); ++j) {
        Rgb d = B[j] - m.exitance[j];
        reflected[j] = Rgb(std::max(d.r, 0.0), std::max(d.g, 0.0), std::max(d.b, 0.0));
    }
    const LightSampler lights(m, opt.power_light_selection);
    const std::vector<Rgb> pane_vb = m.diffusing() ? vertex_radiosity(m, B) : std::vector<Rgb>();
    // One shading point: patch id hit at h by ray r.
    auto shade = [&](const Ray& r, int id, const Hit& h, Rng& rng, size_t& rays) -> Rgb {
        const size_t i = size_t(id);
        // Diffusing glazing reads its radiosity, interpolated, which holds
        // what crossed it from the other face (this gather's rays would not).
        if (m.diffuses(i)) return interpolate(m, pane_vb, B, h, id) * kInvPi;
        Rgb L = m.exitance[i] * kInvPi;
        const Rgb& rho = m.reflectance[i];
        if (rho.is_zero()) return L;
        const Vec3 p = r.org + r.dir * h.t;
        // Direct light: light sampling and the gather ray's hits on emitters,
        // combined by multiple importance sampling (Veach 1997, power heuristic),
        // which tames the 1/r² of emitters next to the shaded point.
        if (!lights.empty()) L += sample_direct(geo, lights, id, p, rng, true, rays);
        if (opt.luminaires && !opt.luminaires->empty())  // and the point lights'
            L += rho *
                 opt.luminaires->sample_irradiance(p, m.normal[i], geo.offset(p, id), rng.uniform(),
                                                   &rays) *
                 kInvPi;
        if (opt.sky)  // and the sun's beam
            L += rho * beam_at(geo, *opt.sky, m.normal[i], geo.offset(p, id), &rays) * kInvPi;
        // One cosine-distributed gather ray: f cos / pdf = rho, incoming radiance (B_j - M_j)/pi.
        double u1 = rng.uniform(), u2 = rng.uniform();
        Vec3 local = sample_cosine_hemisphere(u1, u2);
        if (local.z <= 0) return L;
        Ray g{geo.offset(p, id), to_world(local, m.normal[i]), 0.0, HUGE_VAL};
        Hit gh;
        Rgb w(1.0);  // through clear glass: the panes' reflected B, and what lies beyond
        const int j = geo.trace_glazed(g, &gh, w, [&](int q, const Hit&, const Rgb& wq) {
            L += rho * wq * reflected[size_t(q)] * kInvPi;
            ++rays;
        });
        ++rays;
        if (j == SceneGeometry::kMiss && opt.sky) return L + rho * w * opt.sky->radiance(g.dir);
        if (j < 0) return L;
        L += rho * w * reflected[size_t(j)] * kInvPi;
        if (!m.exitance[size_t(j)].is_zero() && !lights.empty()) {
            double cos_l = -dot(g.dir, m.normal[size_t(j)]);
            double pdf_light =
                cos_l > 0 ? lights.pmf(j) / m.area[size_t(j)] * gh.t * gh.t / cos_l : 0.0;
            double wm = power_heuristic(cosine_hemisphere_pdf(local.z), pdf_light);
            L += rho * w * m.exitance[size_t(j)] * (kInvPi * wm);
        }
        return L;
    };
    // A camera ray: the surface it meets, seen through any clear glass on
    // the way (each pane shaded as a surface, what lies beyond by its transmittance).
    auto gather = [&](const Ray& r, Rng& rng, size_t& rays) -> Rgb {
        Hit h;
        Rgb L(0.0), w(1.0);
        const int id = geo.trace_glazed(r, &h, w, [&](int g, const Hit& hg, const Rgb& wg) {
            L += wg * shade(r, g, hg, rng, rays);
            ++rays;
        });
        ++rays;
        if (id == SceneGeometry::kMiss && opt.sky) return L + w * opt.sky->radiance(r.dir);
        if (id < 0) return L;
        return L + w * shade(r, id, h, rng, rays);
    };
    return render_detail::render_image(cam, opt, gather, stats, variance);
}

}  // namespace radsim
