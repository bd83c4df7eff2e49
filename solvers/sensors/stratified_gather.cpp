#include "solvers/sensors/stratified_gather.h"

#include <algorithm>
#include <cmath>

namespace radsim {

StratifiedGather::StratifiedGather(int first_rays)
    : g_(std::clamp(int(std::sqrt(std::max(first_rays, 1) / 2.0)), 1, 32)),
      first_(std::max(first_rays, 1)),
      strata_(size_t(g_) * size_t(g_)) {}

double StratifiedGather::Stratum::sd() const {
    if (n < 2) return 0.0;
    return std::sqrt(std::max(0.0, (yy - y * y / n) / (n - 1)));
}

void StratifiedGather::push(int stratum, Rng& rng, std::vector<Sample>& out) const {
    const int i = stratum % g_, j = stratum / g_;
    const double u1 = (i + rng.uniform()) / g_, u2 = (j + rng.uniform()) / g_;
    out.push_back({std::min(u1, 1.0), std::min(u2, 1.0), stratum});
}

void StratifiedGather::first_round(Rng& rng, std::vector<Sample>& out) const {
    // first_ = q strata^2 + r: every stratum q points, the first r one more.
    const int cells = int(strata_.size()), q = first_ / cells, r = first_ % cells;
    for (int c = 0; c < cells; ++c)
        for (int k = 0; k < q + (c < r ? 1 : 0); ++k) push(c, rng, out);
}

void StratifiedGather::next_round(int rays, Rng& rng, std::vector<Sample>& out) const {
    const size_t cells = strata_.size();
    for (size_t c = 0; c < cells; ++c) push(int(c), rng, out);
    allocate(rays - int(cells), rng, out);
}

void StratifiedGather::final_round(Rng& rng, std::vector<Sample>& out) const {
    for (size_t c = 0; c < strata_.size(); ++c)
        for (int k = 0; k < strata_[c].n; ++k) push(int(c), rng, out);
}

void StratifiedGather::allocate(int rest, Rng& rng, std::vector<Sample>& out) const {
    const size_t cells = strata_.size();
    double total = 0;
    for (const Stratum& s : strata_) total += s.sd();
    if (!(total > 0) || rest <= 0) return;
    // Systematic rounding of rest * sd_c / sum(sd): `rest` in all, each
    // stratum within one of its share.
    const double offset = rng.uniform();
    double cum = 0;
    for (size_t c = 0; c < cells; ++c) {
        const double before = std::floor(cum + offset);
        cum += rest * strata_[c].sd() / total;
        for (int k = int(std::floor(cum + offset) - before); k > 0; --k) push(int(c), rng, out);
    }
}

void StratifiedGather::add(int stratum, const Rgb& value, double y, const Rgb& part) {
    Stratum& s = strata_[size_t(stratum)];
    s.y += y;
    s.yy += y * y;
    ++s.n;
    s.round_sum += value;
    s.round_part += part;
    s.round_y += y;
    ++s.round_n;
}

void StratifiedGather::end_round() {
    int round_rays = 0;
    for (const Stratum& s : strata_) round_rays += s.round_n;
    if (round_rays == 0) return;
    Rgb e(0.0), ep(0.0);
    double ey = 0;
    for (Stratum& s : strata_) {
        if (s.round_n > 0) {
            e += s.round_sum / double(s.round_n);
            ep += s.round_part / double(s.round_n);
            ey += s.round_y / s.round_n;
            s.q += double(round_rays) * double(round_rays) / s.round_n;
        }
        s.round_sum = s.round_part = Rgb(0.0);
        s.round_y = 0;
        s.round_n = 0;
    }
    const double a = 1.0 / double(strata_.size());
    mix_ += e * (a * round_rays);
    mix_part_ += ep * (a * round_rays);
    mix_y_ += ey * a * round_rays;
    rays_ += round_rays;
}

void StratifiedGather::restart_estimate() {
    for (Stratum& s : strata_) s.q = 0;
    mix_ = mix_part_ = Rgb(0.0);
    mix_y_ = 0;
    rays_ = 0;
}

Rgb StratifiedGather::estimate() const { return rays_ > 0 ? mix_ / double(rays_) : Rgb(0.0); }

Rgb StratifiedGather::estimate_part() const {
    return rays_ > 0 ? mix_part_ / double(rays_) : Rgb(0.0);
}

double StratifiedGather::estimate_y() const { return rays_ > 0 ? mix_y_ / rays_ : 0.0; }

double StratifiedGather::std_error_y() const {
    if (rays_ == 0) return 0.0;
    double v = 0;
    for (const Stratum& s : strata_) v += s.sd() * s.sd() * s.q;
    return std::sqrt(v) / double(strata_.size()) / double(rays_);
}

}  // namespace radsim
