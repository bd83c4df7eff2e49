// The one door to ray tracing (STYLE.md, "The ray tracer behind a narrow
// door"): closest hit, occlusion, and batched versions of both for form-factor
// and sensor work. Implementations are thread-safe for queries.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "core/vec.h"

namespace radsim {

struct Ray {
    Vec3 org, dir;  // dir need not be unit length; t is in units of |dir|
    double tnear = 0, tfar = HUGE_VAL;
};

struct Hit {
    int prim = -1;        // triangle index in the geometry, -1 for a miss
    double t = 0;         // ray parameter of the hit
    double u = 0, v = 0;  // barycentrics of vertices 1 and 2
    bool hit() const { return prim >= 0; }
};

class RayTracer {
  public:
    virtual ~RayTracer() = default;
    virtual Hit intersect(const Ray& r) const = 0;
    virtual bool occluded(const Ray& r) const = 0;
    // Batched queries: out[i] for rays[i]. `coherent` hints that rays share origins/directions.
    virtual void intersect_batch(const Ray* rays, size_t n, Hit* out, bool coherent = false) const;
    virtual void occluded_batch(const Ray* rays, size_t n, uint8_t* out,
                                bool coherent = false) const;
    virtual const char* name() const = 0;
};

// Triangle soup: triangle k has vertices positions[3k..3k+2].
std::unique_ptr<RayTracer> make_embree_tracer(const std::vector<Vec3>& positions);
std::unique_ptr<RayTracer> make_brute_force_tracer(const std::vector<Vec3>& positions);

// Ray-triangle intersection, Möller & Trumbore (1997), in double precision.
bool intersect_triangle(const Ray& r, const Vec3& a, const Vec3& b, const Vec3& c, double& t,
                        double& u, double& v);

}  // namespace radsim
