// The pinhole camera as a sensor that light paths reach (light tracing and
// the t = 1 strategies of bidirectional paths): where a direction from the
// eye lands on the image, and which pixels its filter gives it to. A pixel
// that measures the mean radiance over its area of the image plane has the
// importance W_j(w) = 1 / (ds_x ds_y cos^4 theta) (Veach 1997, §10.2;
// pbrt-v3, PerspectiveCamera::We), ds the pixel's size on the plane at unit
// distance, theta the angle off the view axis; sampling a pixel's camera
// rays uniformly over that area has the density 1 / (ds_x ds_y cos^3 theta)
// per steradian.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "core/camera.h"
#include "solvers/views/path_tracer.h"

namespace radsim {

struct CameraImportance {
    CameraFrame f;
    int w = 0, h = 0;
    double inv_pixel_area = 0;  // 1 / (ds_x ds_y)
    PixelFilter filter = PixelFilter::Box;

    CameraImportance(const Camera& cam, PixelFilter pf) : f(make_camera_frame(cam)), filter(pf) {
        w = std::max(cam.width, 0);
        h = std::max(cam.height, 0);
        if (w > 0 && h > 0)
            inv_pixel_area = double(w) * double(h) / (4 * f.tan_half_h * f.tan_half_v);
    }

    // Raster point of unit direction d from the eye and cos(theta); false
    // behind the camera or beyond every pixel's filter (the tent of an edge
    // pixel reaches half a pixel past the image, as render_path's offsets do).
    bool raster(const Vec3& d, double& px, double& py, double& cos_theta) const {
        cos_theta = dot(d, f.forward);
        if (!(cos_theta > 0)) return false;
        const double sx = dot(d, f.right) / cos_theta / f.tan_half_h;
        const double sy = dot(d, f.up) / cos_theta / f.tan_half_v;
        px = (sx + 1) * 0.5 * w;
        py = (1 - sy) * 0.5 * h;
        const double margin = filter == PixelFilter::Tent ? 0.5 : 0.0;
        return px >= -margin && px < w + margin && py >= -margin && py < h + margin;
    }

    // Adds v to the pixels whose filter covers (px, py): the pixel itself
    // (box), or the tent's up to four neighbours weighted (1-|dx|)(1-|dy|),
    // which is the density render_path draws its offsets from.
    template <class Add>
    void splat(double px, double py, const Rgb& v, Add&& add) const {
        if (filter == PixelFilter::Box) {
            add(size_t(std::min(int(py), h - 1)) * size_t(w) + size_t(std::min(int(px), w - 1)), v);
            return;
        }
        const int x0 = int(std::floor(px - 0.5)), y0 = int(std::floor(py - 0.5));
        for (int y = y0; y <= y0 + 1; ++y)
            for (int x = x0; x <= x0 + 1; ++x) {
                if (x < 0 || y < 0 || x >= w || y >= h) continue;
                const double wt = (1 - std::fabs(px - (x + 0.5))) * (1 - std::fabs(py - (y + 0.5)));
                if (wt > 0) add(size_t(y) * size_t(w) + size_t(x), v * wt);
            }
    }
};

// What light paths add to the image, kept so that the image and its
// variance do not depend on the thread count: each sample's splats merged
// per pixel (append_sample), blocks of samples added in block order (add).
struct Splat {
    size_t pixel;
    Rgb value;
};

struct SplatFilm {
    std::vector<Rgb> sum, sum2;   // per pixel: of the samples' contributions and their squares
    Rgb total{0.0}, total2{0.0};  // of each sample's total over the image
    explicit SplatFilm(size_t pixels) : sum(pixels, Rgb(0.0)), sum2(pixels, Rgb(0.0)) {}

    // Appends one sample's splats to `out`, merged per pixel (a path may
    // land in one pixel twice), and returns their sum; non-finite ones are
    // dropped and counted in *invalid.
    static Rgb append_sample(std::vector<Splat>& sample, std::vector<Splat>& out, size_t* invalid) {
        std::sort(sample.begin(), sample.end(),
                  [](const Splat& a, const Splat& b) { return a.pixel < b.pixel; });
        const size_t start = out.size();
        Rgb total(0.0);
        for (const Splat& s : sample) {
            const Rgb& v = s.value;
            if (!std::isfinite(v.r) || !std::isfinite(v.g) || !std::isfinite(v.b)) {
                if (invalid) ++*invalid;
                continue;
            }
            total += v;
            if (out.size() > start && out.back().pixel == s.pixel)
                out.back().value += v;
            else
                out.push_back(s);
        }
        return total;
    }

    // A block's merged splats and its samples' totals.
    void add(const std::vector<Splat>& splats, const std::vector<Rgb>& totals) {
        for (const Splat& s : splats) {
            sum[s.pixel] += s.value;
            sum2[s.pixel] += s.value * s.value;
        }
        for (const Rgb& t : totals) {
            total += t;
            total2 += t * t;
        }
    }
};

}  // namespace radsim
