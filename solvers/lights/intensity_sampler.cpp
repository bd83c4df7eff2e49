#include "solvers/lights/intensity_sampler.h"

#include <algorithm>
#include <cmath>

#include "core/photometry.h"

namespace radsim {

namespace {

// The direction at height z and azimuth phi.
Vec3 direction(double z, double phi) {
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace

IntensitySampler::IntensitySampler(const PhotometricWeb& web, int nz, int nphi)
    : nz_(std::max(nz, 1)), nphi_(std::max(nphi, 1)) {
    const size_t cells = size_t(nz_) * size_t(nphi_);
    std::vector<double> w(cells, 0.0);
    const double dz = 2.0 / nz_, dphi = 2 * kPi / nphi_;
    double sum = 0;
    for (int b = 0; b < nz_; ++b)
        for (int s = 0; s < nphi_; ++s) {
            double most = 0;
            for (int i = 0; i <= 2; ++i)
                for (int j = 0; j <= 2; ++j) {
                    const double z = std::clamp(-1 + (b + 0.5 * i) * dz, -1.0, 1.0);
                    const double cd = web.intensity(direction(z, (s + 0.5 * j) * dphi));
                    if (std::isfinite(cd)) most = std::max(most, cd);
                }
            w[size_t(b) * nphi_ + s] = most;
            sum += most;
        }
    // The floor: every direction keeps some density (a web that is zero at
    // every grid point is sampled uniformly).
    const double floor = sum > 0 ? 1e-3 * sum / double(cells) : 1.0;
    cdf_.assign(cells + 1, 0.0);
    for (size_t c = 0; c < cells; ++c) cdf_[c + 1] = cdf_[c] + w[c] + floor;
    const double total = cdf_.back();
    for (double& c : cdf_) c /= total;
    cdf_.back() = 1.0;
}

double IntensitySampler::cell_probability(int band, int sector) const {
    const size_t c = size_t(band) * size_t(nphi_) + size_t(sector);
    return cdf_[c + 1] - cdf_[c];
}

Vec3 IntensitySampler::sample(double u0, double u1, double u2, double* pdf) const {
    auto it = std::upper_bound(cdf_.begin() + 1, cdf_.end(), u0);
    const size_t cells = cdf_.size() - 1;
    size_t c = std::min(size_t(it - (cdf_.begin() + 1)), cells - 1);
    while (c + 1 < cells && !(cdf_[c + 1] > cdf_[c])) ++c;  // (no empty cell: the floor)
    const int b = int(c / size_t(nphi_)), s = int(c % size_t(nphi_));
    const double dz = 2.0 / nz_, dphi = 2 * kPi / nphi_;
    if (pdf) *pdf = (cdf_[c + 1] - cdf_[c]) / (dz * dphi);
    return direction(std::clamp(-1 + (b + u1) * dz, -1.0, 1.0), (s + u2) * dphi);
}

int IntensitySampler::cell_of(const Vec3& d) const {
    const int b = std::clamp(int(std::floor((d.z + 1) * 0.5 * nz_)), 0, nz_ - 1);
    double phi = std::atan2(d.y, d.x);
    if (phi < 0) phi += 2 * kPi;
    const int s = std::clamp(int(std::floor(phi / (2 * kPi) * nphi_)), 0, nphi_ - 1);
    return b * nphi_ + s;
}

double IntensitySampler::pdf(const Vec3& d) const {
    const size_t c = size_t(cell_of(d));
    return (cdf_[c + 1] - cdf_[c]) / ((2.0 / nz_) * (2 * kPi / nphi_));
}

}  // namespace radsim
