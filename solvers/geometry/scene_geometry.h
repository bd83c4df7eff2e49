// The patch mesh together with its ray-tracing accelerator: what every solver
// stage traces against.
#pragma once
#include <memory>

#include "core/box_tree.h"
#include "core/patches.h"
#include "core/ray_tracer.h"
#include "solvers/geometry/closed_rooms.h"
#include "solvers/geometry/occluder.h"

namespace radsim {

class SceneGeometry {
  public:
    // `brute_force` selects the reference tracer (tests only).
    explicit SceneGeometry(const PatchMesh& mesh, bool brute_force = false);

    const PatchMesh& mesh() const { return mesh_; }
    const RayTracer& tracer() const { return *tracer_; }
    // Ray offset that keeps secondary rays off the surface they leave, scaled to the scene.
    double epsilon() const { return eps_; }
    // Near end of a ray from a free-floating point (a sensor): no surface of its
    // own to escape, so only round-off is guarded against. Much smaller than
    // epsilon(), so that a sensor a micrometre from an emitter or a wall still
    // sees it (with epsilon() = 2e-6 of the scene diagonal, a room's gather rays
    // would start beyond such a surface).
    double point_epsilon() const { return 1e-3 * eps_; }
    // Where the rays of a sensor at p (facing n) start: p itself, or, when p
    // lies on a surface facing the same way (a sensor placed on the floor),
    // epsilon() off it along n — else its shadow and gather rays would stop on
    // the floor they leave (single-precision Embree reports such hits at up to
    // ~1e-7 of the scene size).
    Vec3 sensor_origin(const Vec3& p, const Vec3& n) const;
    double diagonal() const { return diag_; }
    // True when no surface can hide one patch from another: every patch
    // faces into a convex hull (a closed convex room), so visibility rays are skipped.
    bool convex() const { return convex_; }
    // In a convex scene, true when p lies in front of every surface's plane:
    // then nothing can hide any patch from p either.
    bool sees_all_unoccluded(const Vec3& p) const;

    // Shaft culling (shaft.h): true when no surface other than those of
    // regions skip_a and skip_b enters the shaft between boxes a and b, so
    // that nothing can block a segment from a point of a to a point of b.
    // Surfaces touching the shaft's boundary (within epsilon()) do not count.
    bool shaft_clear(const Box3& a, const Box3& b, int skip_a, int skip_b) const;
    // The converse, certain and conservative (occluder.h): true when region
    // `region` (its boundary PatchMesh::region_rings) has box a strictly on one
    // side of its plane and box b on the other, and every segment between them
    // crosses it more than epsilon() inside its boundary: nothing from a reaches b.
    bool blocks_shaft(int region, const Box3& a, const Box3& b) const;
    // The occluder test along a segment: true when one of the first
    // kBlockerTries surfaces that the segment from `from` to `to` meets is a
    // region, other than `skip_region`, that blocks the whole shaft between
    // boxes a and b (blocks_shaft). False where the segment gets through,
    // meets `target_region` (the target's own surface) first, or none of those
    // surfaces blocks. A light behind a wall then costs a ray or three instead
    // of a shadow test's many (DirectLight's lamps, the hierarchy's cluster
    // links). `rays`, when given, counts the rays cast.
    static constexpr int kBlockerTries = 3;
    bool certainly_blocked(const Vec3& from, const Vec3& to, const Box3& a, const Box3& b,
                           int target_region, int skip_region, uint64_t* rays) const;
    // The closed convex rooms (closed_rooms.h): a patch inside one and facing
    // into it sees nothing outside the room's box, and is seen from nothing there.
    const ClosedRooms& rooms() const { return rooms_; }
    // The tracer's triangles (patch geom_patch[k] for primitive k) in a box tree.
    const BoxTree& triangles() const { return triangles_; }

    // What a ray sees: a patch id, kMiss when it leaves the scene, kBack when it
    // hits the back of a one-sided surface (which absorbs it).
    static constexpr int kMiss = -1, kBack = -2;
    int trace(const Ray& r, Hit* hit = nullptr) const;
    int classify(const Ray& r, const Hit& h) const;
    // Origin for a ray leaving patch `patch` at point p: pushed along the normal.
    Vec3 offset(const Vec3& p, int patch) const { return p + mesh_.normal[patch] * eps_; }
    Vec3 sample_point(int patch, double u1, double u2) const;

    // Clear glazing (core/glazing.h, PatchMesh::transmittance): light crosses a
    // pane straight on, by its transmittance at the angle it meets it.
    bool glazed() const { return mesh_.glazed(); }
    // The transmittance of pane `patch` (either side) for direction d.
    Rgb transmission(int patch, const Vec3& d) const;
    // A path that meets pane `patch` going along d: it passes with the
    // probability tau / (tau + rho) of the pane's shares (u in [0, 1)
    // decides), its weight times `factor` = tau / p; else it is reflected
    // diffusely there, its weight times 1 / (1 - p). Unbiased: the expected
    // factor is tau for passing and 1 for the pane's own reflection (every
    // path estimator crosses glass so).
    struct PaneChoice {
        bool pass = false;
        Rgb factor{1.0};
    };
    PaneChoice choose_at_pane(int patch, const Vec3& d, double u) const {
        const Rgb tau = transmission(patch, d);
        const double ts = tau.sum(), rs = mesh_.reflectance[size_t(patch)].sum();
        const double pt = ts + rs > 0 ? ts / (ts + rs) : 0.0;
        if (u < pt) return {true, tau / pt};
        return {false, Rgb(1 / (1 - pt))};
    }
    // The same ray from just beyond its hit h: the next float above h.t, so
    // that Embree does not return that triangle again, and a surface the pane
    // meets (the floor under a partition) is still found where the ray
    // reaches the joint (a step of epsilon() would step over it).
    Ray beyond(const Ray& r, const Hit& h) const {
        Ray b = r;
        b.tnear = double(std::nextafter(float(h.t), HUGE_VALF));
        return b;
    }
    // A shadow ray's transmittance: 0 where an opaque surface blocks it, else
    // the product of the panes it crosses (occluded() where nothing is glazed);
    // *crossed tells whether it crossed any.
    Rgb segment_transmittance(const Ray& r, bool* crossed = nullptr) const;
    // trace() on through clear glass: for each pane met, visit(id, hit, w)
    // with the weight w of the light before it; returns what the ray meets
    // beyond the panes (kMiss, kBack or a patch) in *hit, with `weight`
    // multiplied by their transmittances. At most kMaxPanes are crossed.
    static constexpr int kMaxPanes = 16;
    template <class Visit>
    int trace_glazed(Ray r, Hit* hit, Rgb& weight, Visit&& visit) const {
        Hit h = tracer_->intersect(r);
        int id = classify(r, h);
        for (int k = 0; id >= 0 && mesh_.clear(size_t(id)) && k < kMaxPanes; ++k) {
            visit(id, h, weight);
            weight = weight * transmission(id, r.dir);
            r = beyond(r, h);
            h = tracer_->intersect(r);
            id = classify(r, h);
        }
        if (hit) *hit = h;
        return id;
    }

  private:
    const PatchMesh& mesh_;
    std::unique_ptr<RayTracer> tracer_;
    double eps_ = 1e-6, diag_ = 1;
    bool convex_ = false;
    BoxTree triangles_;  // the geometry triangles (tracer primitives), for shafts
    std::vector<std::pair<Vec3, double>> planes_;  // n·x >= d for the inside of a convex scene
    std::vector<PlanarOccluder> occluders_;        // by region, from PatchMesh::region_rings
    ClosedRooms rooms_;
};

}  // namespace radsim
