// The range a false-colour display spans: the one asked for, or one that
// shows most of the surface area rather than its extremes.
#pragma once
#include <string>
#include <vector>

namespace radsim {

struct ColourRange {
    double lo = 0, hi = 1;
    bool log_scale = false;  // false when asked for but the data have no positive value
    bool fixed = false;      // given by the user (--range)
};

// Area-weighted percentiles of the values for an automatic range: lo at
// kRangeLowShare of the area, hi at 1 - kRangeHighShare, so that a few small
// patches (a near-black one under a desk, a lamp's) neither crush nor bleach
// the rest. Values outside the range take the end colours.
constexpr double kRangeLowShare = 0.01, kRangeHighShare = 0.005;

// `values` (NaN and infinite ones ignored) with `weights` (the patches'
// areas; empty: equal weights). A log scale spans at most six decades. A
// constant field is centred in a small range ([0, 1] for zeros).
ColourRange automatic_colour_range(const std::vector<double>& values,
                                   const std::vector<double>& weights, bool log_scale);

// The values of isolux lines (`radsim view --isolux`) across [lo, hi]: on a
// linear scale the multiples of a round step (1, 2, 2.5 or 5 times a power
// of ten) that give about `count` lines; on a log scale 1, 2 and 5 times the
// powers of ten. Ascending, inside (lo, hi); none for an empty range.
std::vector<double> contour_levels(double lo, double hi, bool log_scale, int count = 6);

// "" when [lo, hi] can be the range asked for (finite, lo < hi, lo > 0 on a
// log scale), else what is wrong with it, for a one-line error.
std::string colour_range_problem(double lo, double hi, bool log_scale);

}  // namespace radsim
