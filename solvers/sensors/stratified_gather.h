// Adaptive stratified sampling of a sensor point's cosine-weighted hemisphere,
// with the standard error of its own estimate.
#pragma once

#include <vector>

#include "core/sampling.h"
#include "core/vec.h"

namespace radsim {

// The unit square (mapped onto the hemisphere by the concentric disk, which
// keeps strata compact) is cut into G x G strata. The first round samples
// every stratum alike; each further round gives one ray to every stratum and
// the rest to the strata in proportion to their estimated standard deviation
// (Neyman's 1934 optimal allocation; the hemisphere "super-samples" of Ward,
// Rubinstein & Clear 1988, Radiance's -as). Points are iid and jittered
// inside their stratum. Round r's estimate, decided before its samples are
// drawn,
//   E_r = sum_c A_c mean_{c,r},   Var(E_r) = sum_c A_c^2 s_c^2 / n_{c,r}   (A_c = 1/G^2),
// is unbiased, and so is their mix weighted by the rounds' ray counts N_r:
//   E = sum_r N_r E_r / N,        Var(E) = sum_c A_c^2 s_c^2 sum_r N_r^2 / n_{c,r} / N^2,
// with s_c the standard deviation of all of stratum c's samples (spreads():
// at least half the jump to a neighbour across an edge while c has few). (Pooling a
// stratum's samples across rounds instead would be biased low: a stratum whose
// first samples all missed a bright strip gets few more and keeps a low mean;
// measured 12% low under a table.) Where a point sees a bright strip through
// a slit, the strata on the strip carry the variance and get the rays, and the
// error estimate says how far the reading can be trusted, which the spread of
// four whole rounds (the previous rule) did not.
class StratifiedGather {
  public:
    struct Sample {
        double u1, u2;
        int stratum;
    };

    // G = floor(sqrt(first_rays / 2)), within [1, 32]: at least two samples
    // per stratum in the first round (a variance each), first_rays in all.
    // (Four per stratum, G = 22 at 2048 rays, left the slit's strata too wide:
    // 3.6% against 2.5% at the ray limit under the table.)
    explicit StratifiedGather(int first_rays);

    // The first round's points, spread evenly over the strata.
    void first_round(Rng& rng, std::vector<Sample>& out) const;
    // A further round of `rays` points (at least the number of strata): one per
    // stratum, the rest by the strata's standard deviations.
    void next_round(int rays, Rng& rng, std::vector<Sample>& out) const;
    // The round after a pilot (restart_estimate): as many points in each
    // stratum as the pilot put there, so that the estimate's variance is the
    // pilot mix's, which the strata's standard deviations measure.
    void final_round(Rng& rng, std::vector<Sample>& out) const;

    // One sample of the current round: its value (the radiosity its ray
    // found) and that value's luminance; `part`, a part of the value (the
    // sky seen straight), estimated alike (estimate_part).
    void add(int stratum, const Rgb& value, double y, const Rgb& part = Rgb(0.0));
    // Closes the current round: its estimate joins the mix.
    void end_round();
    // Drops the closed rounds from the estimate (they become a pilot: their
    // samples still set the strata's standard deviations, and so the next
    // round's allocation); the rounds after it make the estimate, unbiased
    // whatever the pilot decided.
    void restart_estimate();

    // The adaptive scheme (a sensor point's gather, sensors.cpp): the first
    // round, then rounds of as many rays while the standard error exceeds
    // `rel_error` of (`floor_y` + the estimate) and `max_rays` allow; those
    // rounds are the pilot, and a fresh round with their allocation
    // (final_round) is the estimate. (Stopping when the rounds look good
    // enough biased their own mix high: +0.3% to +1.2% where a point sees
    // the sky through an opening, tests/test_daylight.cpp.) `trace(samples,
    // first)` adds every sample of a round (add); `first` marks the first
    // round. With no error target or no rays to spare the first round is
    // the estimate. Returns the pilot's rays (0 without one).
    struct Budget {
        int max_rays = 0;
        double rel_error = 0;
        double floor_y = 0;  // the reading's part that is not gathered
    };
    template <class Trace>
    int run(Rng& rng, const Budget& b, std::vector<Sample>& samples, Trace&& trace) {
        auto round = [&](bool first) {
            trace(samples, first);
            end_round();
            samples.clear();
        };
        samples.clear();
        first_round(rng, samples);
        round(true);
        if (!(b.max_rays > first_ && b.rel_error > 0)) return 0;
        while (rays() + first_ <= b.max_rays &&
               std_error_y() > b.rel_error * (b.floor_y + estimate_y())) {
            next_round(first_, rng, samples);
            round(false);
        }
        const int pilot = rays();
        restart_estimate();
        final_round(rng, samples);
        round(false);
        return pilot;
    }

    Rgb estimate() const;        // E, over the closed rounds
    Rgb estimate_part() const;   // the same estimator of the samples' parts
    double estimate_y() const;   // its luminance
    double std_error_y() const;  // sqrt(Var(E)) of the luminance
    int rays() const { return rays_; }

  private:
    struct Stratum {
        double y = 0, yy = 0;  // all rounds: sums of the samples' luminance and its square
        int n = 0;
        double q = 0;  // sum_r N_r^2 / n_{c,r} over the closed rounds
        Rgb round_sum{0.0}, round_part{0.0};
        double round_y = 0;
        int round_n = 0;
        double sd() const;  // standard deviation of all its samples (0 below two)
    };
    // Each stratum's standard deviation as allocation and error take it: its
    // samples' own, or, in a stratum of fewer than kTrusted samples that
    // differs from a neighbour by d more than kEdge times the noise (the
    // pooled within-stratum deviation) allows, at least d / 2, the most an
    // edge between the two means can give one stratum. Two samples that
    // both missed a window's edge say nothing of the edge; the neighbour
    // across it does. (Measured at the back of the window room of
    // tests/test_daylight.cpp, open and sunlit: without it 3 of 12 seeds
    // stopped after the first round claiming 0.3%, up to 2.6% off.) Filled
    // into spread_, which the gather's rounds reuse.
    const std::vector<double>& spreads() const;
    mutable std::vector<double> spread_;
    static constexpr int kTrusted = 8;
    static constexpr double kEdge = 4;
    void push(int stratum, Rng& rng, std::vector<Sample>& out) const;
    // `rest` points to the strata in proportion to their standard deviations.
    void allocate(int rest, Rng& rng, std::vector<Sample>& out) const;

    int g_ = 1, first_ = 1, rays_ = 0;
    std::vector<Stratum> strata_;
    Rgb mix_{0.0};  // sum_r N_r E_r
    Rgb mix_part_{0.0};
    double mix_y_ = 0;
};

}  // namespace radsim
