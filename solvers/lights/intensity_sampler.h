// Directions drawn in proportion to a luminaire's intensity distribution:
// the importance sampling of a photometric web that light tracing starts its
// paths with (issue 18: "sample luminaires in proportion to their flux and
// direction"). The sphere of the luminaire frame is cut into nz bands of
// equal height in z = cos(gamma) and nphi sectors, cells of equal solid angle
// 4 pi / (nz nphi) (Archimedes' hat-box theorem); a cell's weight is the
// largest intensity at a 3 x 3 grid of its points, plus a floor of 1e-3 of
// the mean weight so that no direction the web lights has density zero (the
// estimator I(w) / pdf(w) stays unbiased: Veach 1997, Eq. 2.6). Within a cell
// the direction is uniform in solid angle. The density is piecewise constant,
// so sampling is exact and the pdf is known everywhere (pbrt-v4's
// PiecewiseConstant2D, on an equal-area map of the sphere).
#pragma once
#include <vector>

#include "core/photometric_web.h"
#include "core/vec.h"

namespace radsim {

class IntensitySampler {
  public:
    explicit IntensitySampler(const PhotometricWeb& web, int nz = 64, int nphi = 128);

    // A unit direction of the luminaire frame from u0 (the cell) and u1, u2
    // (within it), all in [0, 1); *pdf its density per steradian.
    Vec3 sample(double u0, double u1, double u2, double* pdf) const;
    // The density (1/sr) of direction d (unit, luminaire frame).
    double pdf(const Vec3& d) const;

    int bands() const { return nz_; }
    int sectors() const { return nphi_; }
    // Probability of cell (band, sector).
    double cell_probability(int band, int sector) const;

  private:
    int cell_of(const Vec3& d) const;

    int nz_, nphi_;
    std::vector<double> cdf_;  // size nz*nphi + 1, cdf_.back() == 1
};

}  // namespace radsim
