// The scene's luminaires as point sources (core/luminaire.h): the
// illuminance law E = I(w) cos(theta) / r^2 with one shadow ray, exact for a
// point (IES Lighting Handbook, "the inverse-square cosine law"), at sensor
// points, and their first shot into the patches of the radiosity solution.
// Within ten times the size of a luminaire's luminous opening (the file's
// width and length; its height is not modelled) the opening is an area
// source instead: a grid of points over it, each with its share of the
// web's intensity, each with its shadow ray.
// Light is white: a luminous intensity of I cd is I / 179 W/sr in each channel
// (interface.md, "Units").
#pragma once
#include <cstdint>
#include <vector>

#include "core/luminaire.h"
#include "solvers/geometry/scene_geometry.h"

namespace radsim {

// Where the luminaires' flux goes in the first shot (W, grey).
struct LuminaireShot {
    std::vector<Rgb> irradiance;  // per patch: direct irradiance on its front, W/m²
    double emitted = 0;           // the luminaires' flux
    double front = 0;             // reaching the patches' fronts: sum A H
    double back = 0;              // absorbed by the backs of one-sided surfaces
    double escaped = 0;           // emitted - front - back: leaving through openings
    double excess = 0;            // what the quadrature put past a luminaire's flux, taken out
    double escaped_rays = 0;      // escaped as rays from the luminaires measured it
    // Of `front`, what crossed clear glass to get there: it landed on the
    // pane as well, and is counted once (in the pane's share).
    double transmitted = 0;
    double sun = 0;  // of front + back, the sun's beam (the sky's shot only)
    size_t rays = 0;
};

class PointLights {
  public:
    PointLights(const std::vector<Luminaire>& luminaires, const SceneGeometry& geo);

    bool empty() const { return lum_.empty(); }
    size_t size() const { return lum_.size(); }
    double lumens() const { return lumens_; }
    const std::vector<Luminaire>& luminaires() const { return lum_; }

    // Irradiance at x (unit normal n) from every luminaire; the shadow rays
    // leave from `from` (x when null). `rays` counts them.
    Rgb irradiance(const Vec3& x, const Vec3& n, const Vec3* from, size_t* rays) const;
    // The same estimated from one luminaire chosen in proportion to its flux
    // by u in [0, 1) (unbiased; for the gather's near field).
    Rgb sample_irradiance(const Vec3& x, const Vec3& n, const Vec3& from, double u,
                          size_t* rays) const;

    // The first shot: each patch's mean direct irradiance over stratified
    // points (more where a luminaire is close to the patch for its size),
    // luminaire by luminaire; a luminaire whose shot sums past its flux (the
    // quadrature's error on a closed room) is scaled down to it, so that the
    // energy balance closes. `fate_rays` rays per luminaire, in proportion to
    // its intensity, measure the escaped flux independently.
    LuminaireShot first_shot(uint64_t seed, int fate_rays = 65536) const;

    // Luminaire l's mean irradiance over the triangle `tri` (patch `patch` of
    // the geometry, or a part of it, with the patch's normal; centroid
    // `centre`, area `area`) at stratified points seeded by `key`, as the
    // first shot takes it per patch: on the front, on the back where the
    // patch is one-sided (absorbed there), the part of the front that crossed
    // clear glass, and the front mean's standard error.
    struct TriangleLight {
        double front = 0, back = 0, glazed = 0, sigma = 0;
    };
    TriangleLight on_triangle(size_t l, const Vec3 tri[3], const Vec3& centre, double area,
                              int patch, uint64_t key, size_t* rays) const;
    // Luminaire l's fate rays (`fate_rays` over the sphere): the intensity
    // they carried, the part of it that left the scene, and of that the part
    // that crossed clear glass on the way (by its transmittance).
    struct Fate {
        double all = 0, missed = 0, missed_glazed = 0;
    };
    Fate fate(size_t l, uint64_t seed, int fate_rays, size_t* rays) const;

  private:
    // Irradiance at x (normal n) from luminaire l, the shadow ray from `from`.
    // *through (when given) gains what of it crossed clear glass.
    double from_one(size_t l, const Vec3& x, const Vec3& n, const Vec3& from, size_t* rays,
                    double* through = nullptr) const;

    const SceneGeometry& geo_;
    std::vector<Luminaire> lum_;
    std::vector<double> cdf_;  // by flux, for sample_irradiance
    double lumens_ = 0;
};

}  // namespace radsim
