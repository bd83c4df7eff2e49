// Visibility between a point and emitting surface, by shadow rays on the
// Embree layer: the V of the direct-light integrand F_{p->e} V_{p,e}, shared by
// the direct pass of the form factors, the near pairs and the sensors.
#pragma once
#include <cstdint>
#include <vector>

#include "core/sampling.h"
#include "solvers/geometry/scene_geometry.h"

namespace radsim {

// Whether something other than the emitter's own plane (its planar region)
// blocks the shadow ray: grazing rays from a point a micrometre below a large
// emitter can hit the emitter itself in single precision, and rays a fraction
// of a millimetre under a ceiling towards a lamp set in it the ceiling beside
// the lamp's edge; a hit counts only where the segment crosses the triangle
// in double precision.
bool blocked_short_of(const SceneGeometry& geo, const Ray& ray, int emitter_region);
// The share of the light that gets through: 0 where it is blocked, else the
// product of the clear panes' (grey) transmittances it crosses.
double passed_short_of(const SceneGeometry& geo, const Ray& ray, int emitter_region);

// Irradiance-weighted visible fraction of triangle e seen from (p, n): the
// ratio estimator sum w V / sum w with w = cos cos / r² at stratified points.
double visible_fraction(const SceneGeometry& geo, const Vec3& p, const Vec3& n, int e, int rays,
                        uint64_t seed);

// Visibility to a precision (for sensors, which are few and read alone):
// randomised quasi-Monte Carlo (Owen 1997; L'Ecuyer & Lemieux 2002), the
// stratified estimator of visible_fraction in kCopies independently
// Owen-scrambled copies (sampling.h: owen_scramble), whose mean is the
// estimate and whose spread gives its standard error. `extend` adds points to every copy (the next
// ones of its (0,2)-sequence: a prefix of 2^k points stays stratified). The spread says nothing of
// a sliver that no copy met (where every ray agreed it is 0): the caller bounds that by the rays'
// count.
class VisibilityReplicates {
  public:
    static constexpr int kCopies = 8;
    VisibilityReplicates(const SceneGeometry& geo, const Vec3& p, const Vec3& n, int e,
                         uint64_t seed);
    // Up to `rays` over all the copies (at least one more each).
    void extend(int rays);
    double mean() const { return mean_; }
    double std_error() const { return std_error_; }
    int rays() const { return kCopies * per_copy_; }

  private:
    const SceneGeometry* geo_;
    Vec3 p_, n_;
    int e_;
    Scramble2 scramble_[kCopies];
    double wsum_[kCopies] = {}, vsum_[kCopies] = {};
    int per_copy_ = 0;
    double mean_ = 1, std_error_ = 0;
};

// An emitting surface of several patches (a luminaire): its patches, their
// cumulative area fractions (for stratified points over all of it) and its region.
struct EmitterSurface {
    const std::vector<int>& patches;
    const std::vector<double>& cdf;
    int region;
};

// The same ratio estimator over a whole emitting surface, `rays` stratified
// points chosen by area; `agree` is false when some rays were blocked and
// others were not (the point is in a penumbra).
double surface_visible_fraction(const SceneGeometry& geo, const EmitterSurface& s, const Vec3& p,
                                const Vec3& n, uint64_t seed, int rays, bool& agree);

}  // namespace radsim
