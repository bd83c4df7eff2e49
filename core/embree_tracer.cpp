// Embree 3 behind the RayTracer interface: one device per process with an
// error callback, a static scene built at high quality, single rays and
// ray streams (rtcIntersect1M / rtcOccluded1M) for batches.
#include <embree3/rtcore.h>

#include <cmath>
#include <cstdio>
#include <mutex>
#include <stdexcept>

#include "core/embree_device.h"
#include "core/ray_tracer.h"

namespace radsim {

namespace {

void on_embree_error(void*, RTCError code, const char* msg) {
    std::fprintf(stderr, "radsim: embree error %d: %s\n", int(code), msg ? msg : "");
}

}  // namespace

RTCDevice embree_device() {
    static RTCDevice dev = [] {
        RTCDevice d = rtcNewDevice("verbose=0");
        if (!d) throw std::runtime_error("cannot create the Embree device");
        rtcSetDeviceErrorFunction(d, on_embree_error, nullptr);
        return d;
    }();
    return dev;
}

namespace {

RTCDevice device() { return embree_device(); }

inline float clamp_far(double t) { return std::isfinite(t) && t < 3e38 ? float(t) : INFINITY; }

inline void to_rtc(const Ray& r, RTCRay& o) {
    o.org_x = float(r.org.x);
    o.org_y = float(r.org.y);
    o.org_z = float(r.org.z);
    o.dir_x = float(r.dir.x);
    o.dir_y = float(r.dir.y);
    o.dir_z = float(r.dir.z);
    o.tnear = float(r.tnear);
    o.tfar = clamp_far(r.tfar);
    o.time = 0;
    o.mask = 0xFFFFFFFFu;
    o.id = 0;
    o.flags = 0;
}

class EmbreeTracer final : public RayTracer {
  public:
    explicit EmbreeTracer(const std::vector<Vec3>& pos) {
        scene_ = rtcNewScene(device());
        rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
        rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
        size_t ntri = pos.size() / 3;
        if (ntri > 0) {
            RTCGeometry g = rtcNewGeometry(device(), RTC_GEOMETRY_TYPE_TRIANGLE);
            auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
                g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), pos.size()));
            auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
                g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), ntri));
            if (!v || !idx) throw std::runtime_error("Embree could not allocate the geometry");
            for (size_t i = 0; i < pos.size(); ++i) {
                v[3 * i] = float(pos[i].x);
                v[3 * i + 1] = float(pos[i].y);
                v[3 * i + 2] = float(pos[i].z);
                idx[i] = unsigned(i);
            }
            rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_HIGH);
            rtcCommitGeometry(g);
            rtcAttachGeometry(scene_, g);
            rtcReleaseGeometry(g);
        }
        rtcCommitScene(scene_);
    }
    ~EmbreeTracer() override { rtcReleaseScene(scene_); }

    Hit intersect(const Ray& r) const override {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRayHit rh;
        to_rtc(r, rh.ray);
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene_, &ctx, &rh);
        return to_hit(rh);
    }
    bool occluded(const Ray& r) const override {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRay ray;
        to_rtc(r, ray);
        rtcOccluded1(scene_, &ctx, &ray);
        return ray.tfar < 0;
    }
    void intersect_batch(const Ray* rays, size_t n, Hit* out, bool coherent) const override {
        constexpr size_t kChunk = 256;
        RTCRayHit buf[kChunk];
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags =
            coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
        for (size_t s = 0; s < n; s += kChunk) {
            size_t m = std::min(kChunk, n - s);
            for (size_t i = 0; i < m; ++i) {
                to_rtc(rays[s + i], buf[i].ray);
                buf[i].hit.geomID = RTC_INVALID_GEOMETRY_ID;
                buf[i].hit.primID = RTC_INVALID_GEOMETRY_ID;
            }
            rtcIntersect1M(scene_, &ctx, buf, unsigned(m), sizeof(RTCRayHit));
            for (size_t i = 0; i < m; ++i) out[s + i] = to_hit(buf[i]);
        }
    }
    void occluded_batch(const Ray* rays, size_t n, uint8_t* out, bool coherent) const override {
        constexpr size_t kChunk = 256;
        RTCRay buf[kChunk];
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags =
            coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
        for (size_t s = 0; s < n; s += kChunk) {
            size_t m = std::min(kChunk, n - s);
            for (size_t i = 0; i < m; ++i) to_rtc(rays[s + i], buf[i]);
            rtcOccluded1M(scene_, &ctx, buf, unsigned(m), sizeof(RTCRay));
            for (size_t i = 0; i < m; ++i) out[s + i] = buf[i].tfar < 0;
        }
    }
    const char* name() const override { return "embree"; }
    RTCScene scene() const { return scene_; }

  private:
    static Hit to_hit(const RTCRayHit& rh) {
        Hit h;
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
        h.prim = int(rh.hit.primID);
        h.t = rh.ray.tfar;
        h.u = rh.hit.u;
        h.v = rh.hit.v;
        return h;
    }
    RTCScene scene_ = nullptr;
};

}  // namespace

std::unique_ptr<RayTracer> make_embree_tracer(const std::vector<Vec3>& positions) {
    return std::make_unique<EmbreeTracer>(positions);
}

}  // namespace radsim
