#include "solvers/views/progressive.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/photometry.h"

namespace radsim {

namespace {

// The 95th percentile over the pixels of sqrt(the 5 x 5 window's mean of
// rel2), the window clipped at the image's edges.
double windowed_p95(const std::vector<double>& rel2, int w, int h) {
    const size_t n = rel2.size();
    if (n == 0) return -1;
    constexpr int r = 2;
    std::vector<double> smooth(n);
    for (int py = 0; py < h; ++py)
        for (int px = 0; px < w; ++px) {
            double s = 0;
            int c = 0;
            for (int qy = std::max(0, py - r); qy <= std::min(h - 1, py + r); ++qy)
                for (int qx = std::max(0, px - r); qx <= std::min(w - 1, px + r); ++qx) {
                    s += rel2[size_t(qy) * size_t(w) + size_t(qx)];
                    ++c;
                }
            smooth[size_t(py) * size_t(w) + size_t(px)] = std::sqrt(s / c);
        }
    const size_t q = std::min(n - 1, size_t(std::ceil(0.95 * double(n))) - 1);
    std::nth_element(smooth.begin(), smooth.begin() + std::ptrdiff_t(q), smooth.end());
    return smooth[q];
}

// Each pixel's scale: its luminance, or a tenth of the mean where darker; 0
// for a black image.
std::vector<double> scales(const std::vector<double>& y) {
    double mean = 0;
    for (double v : y) mean += std::max(0.0, v) / double(y.size());
    std::vector<double> s(y.size(), 0.0);
    if (mean > 0)
        for (size_t i = 0; i < y.size(); ++i) s[i] = std::max(y[i], 0.1 * mean);
    return s;
}

}  // namespace

double half_difference_noise(const Image& a, double na, const Image& b, double nb) {
    const size_t n = a.pixels.size();
    if (n == 0 || b.pixels.size() != n || !(na > 0) || !(nb > 0)) return -1;
    const double k = na * nb / ((na + nb) * (na + nb));
    std::vector<double> y(n), rel2(n);
    for (size_t i = 0; i < n; ++i)
        y[i] = luminance_y((a.pixels[i] * na + b.pixels[i] * nb) / (na + nb));
    const std::vector<double> s = scales(y);
    if (s.empty() || !(s[0] > 0)) return 0;  // a black image has no relative noise to speak of
    for (size_t i = 0; i < n; ++i) {
        const double d = luminance_y(a.pixels[i]) - luminance_y(b.pixels[i]);
        rel2[i] = d * d * k / (s[i] * s[i]);
    }
    return windowed_p95(rel2, a.width, a.height);
}

double relative_error_p95(const Image& img, const Image& ref) {
    const size_t n = img.pixels.size();
    if (n == 0 || ref.pixels.size() != n) return -1;
    std::vector<double> y(n), rel2(n);
    for (size_t i = 0; i < n; ++i) y[i] = luminance_y(ref.pixels[i]);
    const std::vector<double> s = scales(y);
    if (!(s[0] > 0)) return 0;
    for (size_t i = 0; i < n; ++i) {
        const double d = luminance_y(img.pixels[i]) - y[i];
        rel2[i] = d * d / (s[i] * s[i]);
    }
    return windowed_p95(rel2, img.width, img.height);
}

Image render_progressive(const RenderPass& pass, RenderOptions opt, double target, int max_spp,
                         RenderStats* stats, Image* variance, ProgressiveResult* result) {
    ProgressiveResult res;
    RenderStats total;
    Image img, var;  // all samples so far: their mean; its pixels' variances (of the mean)
    Image before;    // the mean of all samples before the last pass
    int n_before = 0;
    max_spp = std::max(max_spp, 1);
    const int first = std::clamp(opt.spp, 1, max_spp);
    int next = std::max(1, first / 2);  // the first half
    while (true) {
        opt.first_sample = uint32_t(res.spp);
        opt.spp = next;
        RenderStats st;
        Image v;
        const Image p = pass(opt, &st, &v);
        total.samples += st.samples;
        total.rays += st.rays;
        total.invalid_samples += st.invalid_samples;
        total.seconds += st.seconds;
        // Independent passes, weighted by their samples: the mean's
        // variance is sum (n_k / n)² var_k.
        const double a = double(res.spp), b = double(next), n = a + b;
        before = img;
        n_before = res.spp;
        if (res.spp == 0) {
            img = p;
            var = Image(p.width, p.height);
            for (size_t i = 0; i < v.pixels.size(); ++i) var.pixels[i] = v.pixels[i] / b;
            total.mean_variance = st.mean_variance;
        } else {
            for (size_t i = 0; i < img.pixels.size(); ++i) {
                img.pixels[i] = (img.pixels[i] * a + p.pixels[i] * b) / n;
                var.pixels[i] = (var.pixels[i] * (a * a) + v.pixels[i] / b * (b * b)) / (n * n);
            }
            if (total.mean_variance.r >= 0 && st.mean_variance.r >= 0)
                total.mean_variance =
                    (total.mean_variance * (a * a) + st.mean_variance * (b * b)) / (n * n);
        }
        res.spp += next;
        ++res.passes;
        if (res.spp < first) {  // the second half of the first pass
            next = first - res.spp;
            continue;
        }
        res.noise = n_before > 0 ? half_difference_noise(before, n_before, p, next) : -1;
        res.met = res.noise >= 0 && res.noise <= target;
        if (res.met || res.spp >= max_spp || !std::isfinite(target)) break;
        next = std::min(res.spp, max_spp - res.spp);  // double, within the budget
    }
    if (variance) {
        *variance = var;
        for (Rgb& x : variance->pixels) x = x * double(res.spp);
    }
    if (stats) *stats = total;
    if (result) *result = res;
    return img;
}

}  // namespace radsim
