// Steps 2-4 of the orientation repair (orientation_repair.h): which side of
// each consistent component is its front. No CGAL here (step 1 is
// orientation_components_cgal.cpp); rays through core's RayTracer.
#include "meshing/orientation_repair.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <tuple>

#include "core/ray_tracer.h"
#include "core/sampling.h"

namespace radsim {

const char* repair_reason_name(RepairReason r) {
    switch (r) {
        case RepairReason::Consistency:
            return "consistency";
        case RepairReason::ClosedSolid:
            return "closed_solid";
        case RepairReason::ClosedRoom:
            return "closed_room";
        case RepairReason::FacesLight:
            return "faces_light";
        case RepairReason::Luminaire:
            return "luminaire";
    }
    return "consistency";
}

namespace {

constexpr int kPointsPerPolygon = 16;  // most receiver points on one input polygon
constexpr int kLightSamples = 16;      // luminaire points per receiver point
constexpr int kEmitterPoints = 64;     // points on an emitting component
constexpr int kEmitterRays = 16;       // cosine rays per point and side
constexpr double kEnclosed = 0.75;     // |winding number| of a point inside (0.5 on the surface)

double grey(const Rgb& c) { return (c.r + c.g + c.b) / 3; }

// One input polygon as the repair sees it: a fan of triangles (a concave
// polygon's fan strays outside it; for sampling light that does not matter).
struct Poly {
    Vec3 n;           // unit normal of the input winding
    double area = 0;  // m²
    std::vector<double> fan_cdf;
    bool one_sided = true;
    double exitance = 0;  // grey W/m²
};

Vec3 fan_point(const InputPolygon& p, const Poly& q, Rng& rng) {
    const double u = rng.uniform() * q.fan_cdf.back();
    size_t k = size_t(std::upper_bound(q.fan_cdf.begin(), q.fan_cdf.end(), u) - q.fan_cdf.begin());
    k = std::min(k, q.fan_cdf.size() - 1);
    return triangle_point(p.vertices[0], p.vertices[k + 1], p.vertices[k + 2], rng.uniform(),
                          rng.uniform());
}

// Solid angle of triangle abc seen from the origin (Van Oosterom & Strackee 1983).
double solid_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
    const double la = length(a), lb = length(b), lc = length(c);
    const double num = dot(a, cross(b, c));
    const double den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
    return 2 * std::atan2(num, den);
}

struct Component {
    std::vector<int> polygons;
    Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    double one_sided_area = 0, emitting_area = 0;
    bool closed = false;
    // Decision: flip relative to the consistent winding, and why.
    bool decided = false, flip = false;
    RepairReason reason = RepairReason::Consistency;
};

class Repair {
  public:
    Repair(Scene& scene, uint64_t seed) : scene_(scene), seed_(seed) {}
    OrientationRepair run();

  private:
    void prepare();
    void decide_closed();
    void decide_receivers();
    bool decide_emitters();
    void keep_most_area(Component& c, bool emitting_only);
    Vec3 oriented(int p) const {
        return soup_.reversed[size_t(p)] ? -polys_[size_t(p)].n : polys_[size_t(p)].n;
    }
    // The normal a polygon ends with (two-sided ones are not reversed, but
    // have no back to be hit either).
    Vec3 final_normal(int p) const {
        const Component& c = comps_[size_t(soup_.component[size_t(p)])];
        return c.flip ? -oriented(p) : oriented(p);
    }
    Vec3 emitter_normal(int p) const {
        return emitter_final_ ? final_normal(p) : polys_[size_t(p)].n;
    }

    Scene& scene_;
    uint64_t seed_;
    SoupComponents soup_;
    std::vector<Poly> polys_;
    std::vector<Component> comps_;
    std::vector<int> emitters_;  // emitting one-sided polygons
    std::vector<double> emitter_cdf_;
    double power_ = 0, diag_ = 1, eps_ = 1e-6;
    bool emitter_final_ = false;  // luminaires decided: receivers see their final facing
    std::unique_ptr<RayTracer> tracer_;
    std::vector<int> prim_polygon_;
    size_t rays_ = 0;
};

void Repair::prepare() {
    soup_ = consistent_components(scene_.polygons);
    const size_t n = scene_.polygons.size();
    polys_.resize(n);
    comps_.resize(soup_.count());
    std::vector<Vec3> tris;
    Vec3 lo(HUGE_VAL, HUGE_VAL, HUGE_VAL), hi(-HUGE_VAL, -HUGE_VAL, -HUGE_VAL);
    for (size_t p = 0; p < n; ++p) {
        const InputPolygon& ip = scene_.polygons[p];
        Poly& q = polys_[p];
        const Material& m = scene_.materials[size_t(ip.material)];
        q.n = polygon_normal(ip.vertices);
        q.one_sided = !m.two_sided;
        q.exitance = grey(m.exitance);
        double sum = 0;
        for (size_t k = 1; k + 1 < ip.vertices.size(); ++k) {
            const Vec3 &a = ip.vertices[0], &b = ip.vertices[k], &c = ip.vertices[k + 1];
            sum += 0.5 * length(cross(b - a, c - a));
            q.fan_cdf.push_back(sum);
            tris.insert(tris.end(), {a, b, c});
            prim_polygon_.push_back(int(p));
        }
        q.area = polygon_area(ip.vertices);
        Component& c = comps_[size_t(soup_.component[p])];
        c.polygons.push_back(int(p));
        for (const Vec3& v : ip.vertices) {
            c.lo = vmin(c.lo, v);
            c.hi = vmax(c.hi, v);
        }
        if (q.one_sided) c.one_sided_area += q.area;
        if (q.one_sided && q.exitance > 0 && sum > 0) {
            c.emitting_area += q.area;
            emitters_.push_back(int(p));
            power_ += q.area * q.exitance;
            emitter_cdf_.push_back(power_);
        }
        lo = vmin(lo, c.lo);
        hi = vmax(hi, c.hi);
    }
    for (size_t c = 0; c < comps_.size(); ++c) comps_[c].closed = soup_.closed[c];
    diag_ = n ? std::max(length(hi - lo), 1e-9) : 1.0;
    eps_ = 1e-5 * diag_;
    if (!tris.empty()) tracer_ = make_embree_tracer(tris);
}

// Without other evidence a component keeps the winding of most of its area
// (of its emitting area, for a luminaire): the least change.
void Repair::keep_most_area(Component& c, bool emitting_only) {
    double kept = 0, reversed = 0;
    for (int p : c.polygons) {
        const Poly& q = polys_[size_t(p)];
        if (!q.one_sided || (emitting_only && q.exitance <= 0)) continue;
        (soup_.reversed[size_t(p)] ? reversed : kept) += q.area;
    }
    c.flip = reversed > kept;
    c.reason = RepairReason::Consistency;
}

// Step 2: a closed component bounds a volume, V = sum over its triangles of
// a · (b × c) / 6 (positive for outward normals). It ends outward unless a
// luminaire lies inside it (generalised winding number, Jacobson et al. 2013:
// the solid angle it subtends over 4π, ±1 inside, ±1/2 on it, 0 outside).
void Repair::decide_closed() {
    for (Component& c : comps_) {
        // A closed component that emits may be a luminaire's housing (outward)
        // or a room with a luminous ceiling (inward): its light decides (step 4).
        if (!c.closed || c.one_sided_area <= 0 || c.emitting_area > 0) continue;
        const Vec3 o = (c.lo + c.hi) * 0.5;
        double volume = 0;
        for (int p : c.polygons) {
            const std::vector<Vec3>& v = scene_.polygons[size_t(p)].vertices;
            double s = 0;
            for (size_t k = 1; k + 1 < v.size(); ++k)
                s += dot(v[0] - o, cross(v[k] - o, v[k + 1] - o));
            volume += (soup_.reversed[size_t(p)] ? -s : s) / 6;
        }
        const double size = length(c.hi - c.lo);
        if (!(std::fabs(volume) > 1e-9 * size * size * size)) continue;  // flat: decided by light
        bool encloses = false;
        for (int e : emitters_) {
            if (soup_.component[size_t(e)] == soup_.component[size_t(c.polygons[0])]) continue;
            Vec3 q;
            for (const Vec3& v : scene_.polygons[size_t(e)].vertices) q += v;
            q = q / double(scene_.polygons[size_t(e)].vertices.size());
            if (q.x < c.lo.x || q.y < c.lo.y || q.z < c.lo.z || q.x > c.hi.x || q.y > c.hi.y ||
                q.z > c.hi.z)
                continue;
            double w = 0;
            for (int p : c.polygons) {
                const std::vector<Vec3>& v = scene_.polygons[size_t(p)].vertices;
                double s = 0;
                for (size_t k = 1; k + 1 < v.size(); ++k)
                    s += solid_angle(v[0] - q, v[k] - q, v[k + 1] - q);
                w += soup_.reversed[size_t(p)] ? -s : s;
            }
            if (std::fabs(w) / (4 * M_PI) > kEnclosed) encloses = true;
        }
        c.decided = true;
        c.flip = (volume > 0) == encloses;
        c.reason = encloses ? RepairReason::ClosedRoom : RepairReason::ClosedSolid;
    }
}

// Step 3: open receivers face the light. At points on the component (up to
// kPointsPerPolygon per polygon, by area), kLightSamples luminaire points
// chosen by power give the irradiance on each side, with shadow rays:
//   E ≈ P/N Σ cos θ_e cos θ_r / (π r²)      (direct: the luminaire's front only)
// and the same with |cos θ_e| for the side that sees the luminaires at all.
// Direct light decides; a component that gets none (or under 1% of what it
// sees) faces the side its luminaires are on.
void Repair::decide_receivers() {
    if (emitters_.empty() || !tracer_) {
        for (Component& c : comps_)
            if (!c.decided) keep_most_area(c, c.emitting_area > 0);
        return;
    }
    const double cell = std::max(1e-12, scene_.total_area() / 2e5);
    std::vector<size_t> rays(comps_.size(), 0);
    tbb::parallel_for(size_t(0), comps_.size(), [&](size_t ci) {
        Component& c = comps_[ci];
        if (c.decided || c.emitting_area > 0) return;
        if (c.one_sided_area <= 0) return;
        Rng rng = stream_rng(stream_key(seed_, Stream::OrientationRepair, ci, 0));
        double direct[2] = {0, 0}, view[2] = {0, 0};  // [0] front, [1] back, consistent winding
        for (int p : c.polygons) {
            const Poly& q = polys_[size_t(p)];
            if (!q.one_sided || q.fan_cdf.empty() || q.fan_cdf.back() <= 0) continue;
            const int k = std::clamp(int(std::ceil(q.area / cell)), 1, kPointsPerPolygon);
            const Vec3 n = oriented(p);
            for (int s = 0; s < k; ++s) {
                const Vec3 x = fan_point(scene_.polygons[size_t(p)], q, rng);
                const double w = q.area / k * power_ / kLightSamples;
                for (int m = 0; m < kLightSamples; ++m) {
                    const double u = rng.uniform() * power_;
                    size_t ei =
                        size_t(std::upper_bound(emitter_cdf_.begin(), emitter_cdf_.end(), u) -
                               emitter_cdf_.begin());
                    const int e = emitters_[std::min(ei, emitters_.size() - 1)];
                    const Vec3 y = fan_point(scene_.polygons[size_t(e)], polys_[size_t(e)], rng);
                    const Vec3 d = y - x;
                    const double r2 = std::max(length2(d), eps_ * eps_ * 1e4);
                    const double r = std::sqrt(r2);
                    const double cos_r = dot(n, d) / r, cos_e = -dot(emitter_normal(e), d) / r;
                    if (cos_r == 0 || cos_e == 0) continue;
                    const int side = cos_r > 0 ? 0 : 1;
                    Ray ray;
                    ray.org = x + n * (cos_r > 0 ? eps_ : -eps_);
                    ray.dir = y - ray.org;
                    const double len = length(ray.dir);
                    if (len <= 2 * eps_) continue;
                    ray.tfar = 1 - eps_ / len;
                    ++rays[ci];
                    if (tracer_->occluded(ray)) continue;
                    const double g = w * std::fabs(cos_r * cos_e) / (M_PI * r2);
                    view[side] += g;
                    if (cos_e > 0) direct[side] += g;
                }
            }
        }
        const double d = direct[0] + direct[1], v = view[0] + view[1];
        if (d > 0 && d >= 0.01 * v) {
            c.decided = true;
            c.flip = direct[1] > direct[0];
            c.reason = RepairReason::FacesLight;
        } else if (v > 0) {
            c.decided = true;
            c.flip = view[1] > view[0];
            c.reason = RepairReason::FacesLight;
        }
    });
    for (size_t k : rays) rays_ += k;
    for (Component& c : comps_)
        if (!c.decided && c.emitting_area <= 0) keep_most_area(c, false);
}

// Step 4: a luminaire's light should land on fronts. From points on its
// emitting polygons, kEmitterRays cosine rays leave each side; a hit on a
// one-sided polygon's back (by its repaired winding) is light absorbed
// unseen. The component flips when its front sends most of its light into
// backs and its other side would put more on fronts. True when one flipped.
bool Repair::decide_emitters() {
    bool any = false;
    for (size_t ci = 0; ci < comps_.size(); ++ci) {
        Component& c = comps_[ci];
        if (c.emitting_area <= 0) continue;
        keep_most_area(c, true);
        if (!tracer_) continue;
        Rng rng = stream_rng(stream_key(seed_, Stream::OrientationRepair, ci, 1));
        double front[2] = {0, 0}, back[2] = {0, 0};  // [side]: 0 the kept facing, 1 the other
        for (int p : c.polygons) {
            const Poly& q = polys_[size_t(p)];
            if (!q.one_sided || q.exitance <= 0 || q.fan_cdf.empty() || q.fan_cdf.back() <= 0)
                continue;
            const int k = std::max(1, int(std::lround(kEmitterPoints * q.area / c.emitting_area)));
            const Vec3 n = c.flip ? -oriented(p) : oriented(p);
            for (int s = 0; s < k; ++s) {
                const Vec3 x = fan_point(scene_.polygons[size_t(p)], q, rng);
                for (int side = 0; side < 2; ++side) {
                    const Vec3 ns = side == 0 ? n : -n;
                    for (int j = 0; j < kEmitterRays; ++j) {
                        Ray ray;
                        ray.org = x + ns * eps_;
                        ray.dir =
                            to_world(sample_cosine_hemisphere(rng.uniform(), rng.uniform()), ns);
                        ++rays_;
                        const Hit h = tracer_->intersect(ray);
                        if (!h.hit()) continue;
                        const int hp = prim_polygon_[size_t(h.prim)];
                        if (hp == p) continue;
                        // The component's own polygons turn with it.
                        Vec3 nh = final_normal(hp);
                        if (side == 1 && soup_.component[size_t(hp)] == int(ci)) nh = -nh;
                        const bool on_front = !polys_[size_t(hp)].one_sided || dot(ray.dir, nh) < 0;
                        (on_front ? front : back)[side] += 1;
                    }
                }
            }
        }
        c.decided = true;
        if (back[0] > front[0] && front[1] > front[0]) {
            c.flip = !c.flip;
            c.reason = RepairReason::Luminaire;
            any = true;
        }
    }
    return any;
}

OrientationRepair Repair::run() {
    const auto t0 = std::chrono::steady_clock::now();
    OrientationRepair out;
    prepare();
    decide_closed();
    decide_receivers();
    if (decide_emitters()) {
        // A luminaire turned round lights other surfaces: decide the open
        // receivers again by its new facing (the luminaires stay as decided).
        emitter_final_ = true;
        for (Component& c : comps_)
            if (c.emitting_area <= 0 && c.reason != RepairReason::ClosedSolid &&
                c.reason != RepairReason::ClosedRoom)
                c.decided = false;
        decide_receivers();
    }

    // Apply: a polygon is reversed when its consistent winding and its
    // component's flip disagree with the input (two-sided ones never are).
    out.components = comps_.size();
    std::map<std::pair<int, RepairReason>,
             std::pair<RepairedGroup, std::set<std::tuple<long, long, long, long>>>>
        groups;
    for (const Component& c : comps_) out.closed_components += c.closed;
    for (size_t p = 0; p < scene_.polygons.size(); ++p) {
        const Component& c = comps_[size_t(soup_.component[p])];
        const Poly& q = polys_[p];
        if (!q.one_sided || !(bool(soup_.reversed[p]) != c.flip)) continue;
        InputPolygon& ip = scene_.polygons[p];
        std::reverse(ip.vertices.begin(), ip.vertices.end());
        // A polygon reversed against its component's decision was only made
        // to agree with its neighbours.
        const RepairReason why = c.flip ? c.reason : RepairReason::Consistency;
        auto& [g, planes] = groups[{ip.material, why}];
        g.material = ip.material;
        g.reason = why;
        ++g.polygons;
        g.area_m2 += q.area;
        const Vec3 n = -q.n;
        const double d = dot(n, ip.vertices[0]);
        planes.insert({std::lround(n.x * 64), std::lround(n.y * 64), std::lround(n.z * 64),
                       std::lround(d / (1e-4 * diag_))});
        ++out.reversed_polygons;
        out.reversed_area_m2 += q.area;
    }
    for (auto& [key, v] : groups) {
        v.first.regions = int(v.second.size());
        out.groups.push_back(v.first);
    }
    std::sort(out.groups.begin(), out.groups.end(),
              [](auto& a, auto& b) { return a.area_m2 > b.area_m2; });
    out.rays = rays_;
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace

OrientationRepair repair_orientation(Scene& scene, uint64_t seed) {
    Repair r(scene, seed);
    return r.run();
}

}  // namespace radsim
