#include "viewer/colour_range.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <utility>

namespace radsim {

namespace {

// The smallest value below which at least `share` of the total weight lies
// (`v` sorted by value).
double weighted_quantile(const std::vector<std::pair<double, double>>& v, double total,
                         double share) {
    double below = 0;
    for (const auto& [value, w] : v) {
        below += w;
        if (below >= share * total) return value;
    }
    return v.back().first;
}

}  // namespace

ColourRange automatic_colour_range(const std::vector<double>& values,
                                   const std::vector<double>& weights, bool log_scale) {
    ColourRange r;
    r.log_scale = log_scale;
    std::vector<std::pair<double, double>> v;  // (value, weight)
    for (size_t i = 0; i < values.size(); ++i) {
        const double w = weights.empty() ? 1.0 : weights[i];
        if (!std::isfinite(values[i]) || !(w > 0) || !std::isfinite(w)) continue;
        if (log_scale && !(values[i] > 0)) continue;  // a log scale shows the positive ones
        v.push_back({values[i], w});
    }
    if (log_scale && v.empty()) {
        r.log_scale = false;  // no positive value: linear over what there is
        return automatic_colour_range(values, weights, false);
    }
    if (v.empty()) return r;  // nothing finite: [0, 1]
    std::sort(v.begin(), v.end());
    const double total = std::accumulate(v.begin(), v.end(), 0.0,
                                         [](double s, const auto& p) { return s + p.second; });
    r.lo = weighted_quantile(v, total, kRangeLowShare);
    r.hi = weighted_quantile(v, total, 1 - kRangeHighShare);
    if (r.log_scale) {
        r.lo = std::max(r.lo, r.hi * 1e-6);  // six decades at most
        if (r.lo >= r.hi) r.lo = r.hi / 10;
    } else if (r.lo >= r.hi) {
        const double d = 0.05 * std::fabs(r.lo);
        if (r.lo == 0)
            r.hi = 1;
        else
            r.lo -= d, r.hi += d;
    }
    return r;
}

std::string colour_range_problem(double lo, double hi, bool log_scale) {
    char buf[160];
    if (!std::isfinite(lo) || !std::isfinite(hi)) return "must be two finite numbers MIN,MAX";
    if (!(lo < hi)) {
        std::snprintf(buf, sizeof buf, "%g,%g: MIN must be below MAX", lo, hi);
        return buf;
    }
    if (log_scale && !(lo > 0)) {
        std::snprintf(buf, sizeof buf, "%g,%g: a log scale (--log) needs MIN above 0", lo, hi);
        return buf;
    }
    return "";
}

std::vector<double> contour_levels(double lo, double hi, bool log_scale, int count) {
    std::vector<double> levels;
    if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi) || count < 1) return levels;
    if (log_scale) {
        if (!(lo > 0)) return levels;
        for (double decade = std::pow(10.0, std::floor(std::log10(lo))); decade <= hi; decade *= 10)
            for (const double m : {1.0, 2.0, 5.0}) {
                const double v = m * decade;
                if (v > lo && v < hi) levels.push_back(v);
            }
        return levels;
    }
    const double raw = (hi - lo) / count, p = std::pow(10.0, std::floor(std::log10(raw)));
    double step = 10 * p;
    for (const double m : {1.0, 2.0, 2.5, 5.0})
        if (m * p >= raw) {
            step = m * p;
            break;
        }
    for (double k = std::floor(lo / step) + 1; k * step < hi; ++k) levels.push_back(k * step);
    return levels;
}

}  // namespace radsim
