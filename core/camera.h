// Pinhole camera ray generation for radsim::Camera (interface.md, "cameras":
// fov_deg is the vertical field of view). Pixel coordinates run 0..width to
// the right and 0..height downwards: row 0 is the top row of the image, as in
// radsim::Image. Pixel (x, y) covers [x, x+1) x [y, y+1); its centre is (x+0.5, y+0.5).
#pragma once
#include <cmath>

#include "core/photometry.h"
#include "core/ray_tracer.h"
#include "core/scene.h"
#include "core/vec.h"

namespace radsim {

// The camera's orthonormal frame, precomputed once per image.
struct CameraFrame {
    Vec3 eye, forward, right, up;  // right-handed: right = forward x up_hint
    double tan_half_v = 0, tan_half_h = 0;
    double width = 1, height = 1;
};

inline CameraFrame make_camera_frame(const Camera& c) {
    CameraFrame f;
    f.eye = c.eye;
    f.forward = normalize(c.target - c.eye);
    if (length2(f.forward) == 0) f.forward = {0, 0, -1};  // eye == target: look down -z
    Vec3 r = cross(f.forward, c.up);
    if (length2(r) < 1e-24 * length2(c.up)) {
        // Up parallel to the view direction: any perpendicular will do.
        Vec3 t, b;
        orthonormal_basis(f.forward, t, b);
        r = t;
    }
    f.right = normalize(r);
    f.up = cross(f.right, f.forward);
    f.width = c.width > 0 ? c.width : 1;
    f.height = c.height > 0 ? c.height : 1;
    f.tan_half_v = std::tan(0.5 * c.fov_deg * kPi / 180.0);
    f.tan_half_h = f.tan_half_v * f.width / f.height;  // square pixels
    return f;
}

// Unit-direction primary ray through image point (px, py) in pixel units.
inline Ray camera_ray(const CameraFrame& f, double px, double py) {
    double sx = (2 * px / f.width - 1) * f.tan_half_h;
    double sy = (1 - 2 * py / f.height) * f.tan_half_v;
    Ray r;
    r.org = f.eye;
    r.dir = normalize(f.forward + f.right * sx + f.up * sy);
    return r;
}

inline Ray camera_ray(const Camera& c, double px, double py) {
    return camera_ray(make_camera_frame(c), px, py);
}

}  // namespace radsim
