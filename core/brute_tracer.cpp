// Brute-force reference tracer: every ray against every triangle. Slow, but
// independent of Embree, so tests can cross-check the accelerated one.
#include "core/ray_tracer.h"

namespace radsim {

namespace {

class BruteForceTracer final : public RayTracer {
  public:
    explicit BruteForceTracer(const std::vector<Vec3>& p) : pos_(p) {}
    Hit intersect(const Ray& r) const override {
        Hit h;
        Ray ray = r;
        for (size_t k = 0; k * 3 < pos_.size(); ++k) {
            double t, u, v;
            if (intersect_triangle(ray, pos_[3 * k], pos_[3 * k + 1], pos_[3 * k + 2], t, u, v)) {
                h.prim = int(k);
                h.t = t;
                h.u = u;
                h.v = v;
                ray.tfar = t;
            }
        }
        return h;
    }
    bool occluded(const Ray& r) const override {
        for (size_t k = 0; k * 3 < pos_.size(); ++k) {
            double t, u, v;
            if (intersect_triangle(r, pos_[3 * k], pos_[3 * k + 1], pos_[3 * k + 2], t, u, v))
                return true;
        }
        return false;
    }
    const char* name() const override { return "brute-force"; }

  private:
    std::vector<Vec3> pos_;
};

}  // namespace

std::unique_ptr<RayTracer> make_brute_force_tracer(const std::vector<Vec3>& positions) {
    return std::make_unique<BruteForceTracer>(positions);
}

}  // namespace radsim
