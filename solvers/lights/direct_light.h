// Direct light from the emitters at a point: for every emitting patch, the
// closed-form point-to-patch factor (point_polygon.h) times the fraction of it
// that is visible. Visibility is estimated per luminaire first (a connected
// piece of emitting surface) with shadow rays to stratified points over all
// of it; only where those rays disagree (the point is in a penumbra) is it
// refined per patch. No shadow ray is cast where nothing can block one: a
// point inside a convex enclosure, or a receiver whose shaft to a luminaire
// no other surface enters (shaft.h); and one ray, not 64, where a wall
// certainly blocks the whole shaft (occluder.h); none where the luminaire is
// shut in a closed room the point is not in (closed_rooms.h). Shared by the form factors
// (receiver points) and the sensors.
#pragma once
#include <atomic>
#include <cstdint>
#include <utility>
#include <vector>

#include "solvers/geometry/scene_geometry.h"
#include "solvers/geometry/visibility.h"

namespace radsim {

// Visibility in a penumbra to a precision (for sensors, which are few and
// read alone): each emitter patch's V by replicates (VisibilityReplicates),
// first_rays each, then the rays of the patch that adds most to the variance
// of the point's direct light doubled (up to max_rays a patch) until its
// standard error is at most rel x max(the visible part, floor x the unoccluded).
// (With 128 rays a patch, a floor point by the Cornell box's tall block read
// its direct light 2-5% apart by the seed, as much as the answer's tolerance.)
struct PenumbraTarget {
    int first_rays = 256, max_rays = 16384;
    double rel = 0.003, floor = 0.02;
};

class DirectLight {
  public:
    // `use_convexity`: skip shadow rays from points that see every patch unhindered (a convex
    // scene); `use_shafts`: skip them for a receiver and a luminaire whose shaft nothing else
    // enters.
    explicit DirectLight(const SceneGeometry& geo, bool use_convexity = true,
                         bool use_shafts = true);

    bool empty() const { return groups_.empty(); }
    size_t emitter_count() const { return count_; }
    // Distance from p to the nearest emitting region's bounding sphere (0 inside it).
    double nearest_distance(const Vec3& p) const;

    // Appends (emitter patch, F_{p->e} V_e) for every emitter patch seen from the
    // point p with unit normal n. `skip_region` excludes the point's own region.
    // `rays` counts shadow rays cast. The shadow rays leave from `from` when
    // given (a sensor lying on a surface: SceneGeometry::sensor_origin), the
    // closed forms are those of p itself: F varies as the height over an
    // emitter's plane, and a sensor beside a lamp a micrometre under the
    // ceiling that holds it would otherwise read F at epsilon() off.
    // With a `target`, a penumbra's V is estimated per patch to that
    // precision (also for a luminaire of one patch), and `var` (when given)
    // gets each entry's variance beside `out` (0 where V is not estimated
    // per patch).
    void factors(const Vec3& p, const Vec3& n, int skip_region, uint64_t seed, int vis_rays,
                 std::vector<std::pair<int, double>>& out, size_t* rays = nullptr,
                 const Vec3* from = nullptr, const PenumbraTarget* target = nullptr,
                 std::vector<double>* var = nullptr) const;

    // For a receiver patch sampled at `points` (already pushed off the surface):
    // adds sum_k F_{p_k->e} V_k,e to acc[e] for every emitter patch e (touched
    // lists the entries set). Visibility is decided per emitting region from
    // at least 64 coarse rays first (one per point, cycling): all clear or all
    // blocked settles it for the whole receiver; only a receiver that sees a
    // region partly pays for shadow rays per emitter patch, at the first
    // `vis_points` points (0: all), whose visible fraction then scales the
    // closed forms summed over all the points: the closed forms are cheap,
    // shadow rays are not.
    void receiver_factors(const std::vector<Vec3>& points, const Vec3& n, int skip_region,
                          uint64_t seed, int vis_rays, std::vector<double>& acc,
                          std::vector<int>& touched, size_t* rays = nullptr,
                          size_t vis_points = 0) const;

    // Per-thread work space of patch_factors: factor sums by emitter patch (all
    // zero between calls once the touched entries are cleared), and the points.
    struct Scratch {
        std::vector<double> sum;
        std::vector<int> touched;
        std::vector<Vec3> points;
    };
    Scratch make_scratch() const;

    // receiver_factors at `points` stratified points (Sobol) of patch r, pushed
    // off its surface, into s.sum / s.touched (the caller reads and clears them).
    void patch_factors(int r, int points, uint64_t seed, int vis_rays, Scratch& s,
                       size_t* rays = nullptr, int vis_points = 0) const;

    // (receiver, luminaire) pairs tested by shaft culling so far, and those found clear.
    size_t shafts_tested() const { return shafts_tested_.load(); }
    size_t shafts_clear() const { return shafts_clear_.load(); }
    // Of the others, those found certainly blocked (a wall across the whole
    // shaft, or the walls of the closed room the luminaire is in).
    size_t shafts_blocked() const { return shafts_blocked_.load(); }

    // Where a region's group rays from a point all come back blocked, check
    // its patches one by one before taking it as hidden (for sensors: the
    // sliver of a lamp seen past an edge may be all the direct light a point
    // in a shadow gets, and 256 rays over the whole lamp can miss it).
    void confirm_hidden(bool on) { confirm_hidden_ = on; }

    // Irradiance sum_e M_e F_{p->e} V_e; with a `target`, penumbrae to that
    // precision and the standard error of its luminance (Y) in `std_error_y`.
    Rgb irradiance(const Vec3& p, const Vec3& n, uint64_t seed, int vis_rays,
                   size_t* rays = nullptr, const Vec3* from = nullptr,
                   const PenumbraTarget* target = nullptr, double* std_error_y = nullptr) const;

  private:
    struct Group {
        std::vector<int> patches;
        std::vector<double> cdf;  // by area, for stratified points over the region
        Vec3 centre;
        double radius = 0;
        std::vector<double> patch_radius;  // of each patch around its centroid
        Box3 box;                          // of all its vertices
        int region = -1;
        int room = -1;  // the closed room all its patches lie in (closed_rooms.h), or -1
    };
    // A group shut in a closed room lights nothing beyond the room's box.
    bool shut_away(const Group& g, const Box3& points) const {
        if (g.room < 0 || geo_.rooms().box(g.room).overlaps(points)) return false;
        shafts_blocked_.fetch_add(1, std::memory_order_relaxed);
        return true;
    }
    // Whether nothing can block a segment from the box of `points` to group g.
    bool shaft_clear(const Box3& points, const Group& g, int skip_region) const;
    // Whether one of the first surfaces a ray from `from` towards the group's
    // centre meets is a region that blocks the whole shaft (SceneGeometry::
    // blocks_shaft): a lamp behind a wall then costs a ray or three instead of
    // the coarse test's 64. The second form is for any target box and its
    // centre on `region` (a single patch of a group).
    bool certainly_blocked(const Box3& points, const Vec3& from, const Group& g, int skip_region,
                           size_t* rays) const;
    bool certainly_blocked(const Box3& points, const Vec3& from, const Vec3& centre,
                           const Box3& target, int region, int skip_region, size_t* rays) const;
    // Visible fraction of group g from p (irradiance-weighted ratio estimator);
    // `agree` is false when some rays were blocked and others were not.
    double group_visibility(const Group& g, const Vec3& p, const Vec3& n, uint64_t seed, int rays,
                            bool& agree) const;
    // The penumbra's per-patch V to `t` from o: out[start..] hold the
    // closed forms on entry, F V on return; var[start..] their variances.
    void penumbra_to_target(const Vec3& o, const Vec3& n, uint64_t gseed, const PenumbraTarget& t,
                            std::vector<std::pair<int, double>>& out, size_t start,
                            std::vector<double>* var, size_t* rays) const;

    const SceneGeometry& geo_;
    bool use_convexity_ = true, use_shafts_ = true, confirm_hidden_ = false;
    mutable std::atomic<size_t> shafts_tested_{0}, shafts_clear_{0}, shafts_blocked_{0};
    std::vector<Group> groups_;
    size_t count_ = 0;
};

}  // namespace radsim
