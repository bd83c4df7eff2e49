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

const std::vector<double>& StratifiedGather::spreads() const {
    // The samples' pooled within-stratum variance: the noise level against
    // which a difference between neighbours is an edge.
    double pooled = 0;
    int counted = 0;
    for (const Stratum& s : strata_)
        if (s.n >= 2) pooled += s.sd() * s.sd(), ++counted;
    pooled = counted > 0 ? pooled / counted : 0.0;
    std::vector<double>& out = spread_;
    out.resize(strata_.size());
    for (int j = 0; j < g_; ++j)
        for (int i = 0; i < g_; ++i) {
            const Stratum& s = strata_[size_t(j * g_ + i)];
            double sd = s.sd();
            if (s.n > 0 && s.n < kTrusted) {
                const double m = s.y / s.n;
                auto edge = [&](int a, int b) {
                    if (a < 0 || b < 0 || a >= g_ || b >= g_) return;
                    const Stratum& t = strata_[size_t(b * g_ + a)];
                    if (t.n == 0) return;
                    const double d = std::fabs(m - t.y / t.n);
                    if (d * d > kEdge * kEdge * pooled * (1.0 / s.n + 1.0 / t.n))
                        sd = std::max(sd, 0.5 * d);
                };
                edge(i - 1, j), edge(i + 1, j), edge(i, j - 1), edge(i, j + 1);
            }
            out[size_t(j * g_ + i)] = sd;
        }
    return out;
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
    const std::vector<double>& sd = spreads();
    double total = 0;
    for (double v : sd) total += v;
    if (!(total > 0) || rest <= 0) return;
    // Systematic rounding of rest * sd_c / sum(sd): `rest` in all, each
    // stratum within one of its share.
    const double offset = rng.uniform();
    double cum = 0;
    for (size_t c = 0; c < cells; ++c) {
        const double before = std::floor(cum + offset);
        cum += rest * sd[c] / total;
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
    const std::vector<double>& sd = spreads();
    double v = 0;
    for (size_t c = 0; c < strata_.size(); ++c) v += sd[c] * sd[c] * strata_[c].q;
    return std::sqrt(v) / double(strata_.size()) / double(rays_);
}

}  // namespace radsim
