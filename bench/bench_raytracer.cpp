// Mrays/s of occlusion rays through radsim's RayTracer interface against
// Embree called directly on the same rays and the same triangles, coherent
// (one origin, a fan of directions: like a gather from a point) and
// incoherent (random origins on patches, cosine directions: like form
// factors), on the Cornell box and the FZK-Haus, at 1 and 2 threads.
//
//   build/release/bench/bench_raytracer --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <map>
#include <memory>

#include "core/sampling.h"
#include "core/scene_reader.h"
#include "meshing/mesher.h"
#include "solvers/geometry/scene_geometry.h"

using namespace radsim;

namespace {

struct Fixture {
    PatchMesh mesh;
    std::unique_ptr<SceneGeometry> geo;
    RTCDevice dev = nullptr;
    RTCScene scene = nullptr;
    std::vector<Ray> coherent, incoherent;
};

Fixture& fixture(const std::string& name) {
    static std::map<std::string, std::unique_ptr<Fixture>> cache;
    auto& f = cache[name];
    if (f) return *f;
    f = std::make_unique<Fixture>();
    Scene s = read_scene_file(std::string(RADSIM_SOURCE_DIR) + "/data/" + name + "/scene.json");
    MeshingOptions mo;
    mo.max_patch_area = s.settings.max_patch_area;
    f->mesh = mesh_scene(s, mo);
    f->geo = std::make_unique<SceneGeometry>(f->mesh);
    // The same triangles in an Embree scene of our own, built the same way.
    f->dev = rtcNewDevice(nullptr);
    f->scene = rtcNewScene(f->dev);
    rtcSetSceneBuildQuality(f->scene, RTC_BUILD_QUALITY_HIGH);
    rtcSetSceneFlags(f->scene, RTC_SCENE_FLAG_ROBUST);
    RTCGeometry g = rtcNewGeometry(f->dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    size_t nt = f->mesh.geom_patch.size();
    auto* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, 3 * nt));
    auto* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, nt));
    for (size_t k = 0; k < nt; ++k)
        for (int c = 0; c < 3; ++c) {
            Vec3 p = f->mesh.vertex(f->mesh.geom_patch[k], c);
            v[9 * k + 3 * c] = float(p.x);
            v[9 * k + 3 * c + 1] = float(p.y);
            v[9 * k + 3 * c + 2] = float(p.z);
            idx[3 * k + c] = unsigned(3 * k + c);
        }
    rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_HIGH);
    rtcCommitGeometry(g);
    rtcAttachGeometry(f->scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(f->scene);
    // 1M rays of each kind, as the solvers make them.
    Rng rng(3);
    const size_t N = 1 << 20;
    Vec3 centre = f->mesh.centroid[f->mesh.size() / 2] + f->mesh.normal[f->mesh.size() / 2] * 0.1;
    for (size_t k = 0; k < N; ++k) {
        int p = int(rng.next() % f->mesh.size());
        Vec3 o = f->geo->offset(f->geo->sample_point(p, rng.uniform(), rng.uniform()), p);
        Vec3 d =
            to_world(sample_cosine_hemisphere(rng.uniform(), rng.uniform()), f->mesh.normal[p]);
        f->incoherent.push_back({o, d, 0, HUGE_VAL});
        Vec3 dc = to_world(
            sample_cosine_hemisphere(van_der_corput(uint32_t(k), 0), sobol2(uint32_t(k), 0)),
            f->mesh.normal[f->mesh.size() / 2]);
        f->coherent.push_back({centre, dc, 0, HUGE_VAL});
    }
    return *f;
}

const char* kScenes[] = {"cornell-box", "fzk-haus"};

// args: scene index, coherent?, threads
void BM_Interface(benchmark::State& st) {
    Fixture& f = fixture(kScenes[st.range(0)]);
    const auto& rays = st.range(1) ? f.coherent : f.incoherent;
    tbb::task_arena arena(int(st.range(2)));
    std::vector<uint8_t> out(rays.size());
    for (auto _ : st) {
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 4096),
                              [&](const tbb::blocked_range<size_t>& r) {
                                  f.geo->tracer().occluded_batch(rays.data() + r.begin(), r.size(),
                                                                 out.data() + r.begin(),
                                                                 st.range(1) != 0);
                              });
        });
        benchmark::DoNotOptimize(out.data());
    }
    st.counters["Mrays/s"] = benchmark::Counter(double(rays.size()) * st.iterations() / 1e6,
                                                benchmark::Counter::kIsRate);
}

void BM_EmbreeDirect(benchmark::State& st) {
    Fixture& f = fixture(kScenes[st.range(0)]);
    const auto& rays = st.range(1) ? f.coherent : f.incoherent;
    tbb::task_arena arena(int(st.range(2)));
    std::vector<uint8_t> out(rays.size());
    for (auto _ : st) {
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 4096),
                              [&](const tbb::blocked_range<size_t>& r) {
                                  RTCIntersectContext ctx;
                                  rtcInitIntersectContext(&ctx);
                                  ctx.flags = st.range(1) ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT
                                                          : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
                                  RTCRay buf[256];
                                  for (size_t s = r.begin(); s < r.end(); s += 256) {
                                      size_t m = std::min<size_t>(256, r.end() - s);
                                      for (size_t i = 0; i < m; ++i) {
                                          const Ray& q = rays[s + i];
                                          RTCRay& o = buf[i];
                                          o.org_x = float(q.org.x);
                                          o.org_y = float(q.org.y);
                                          o.org_z = float(q.org.z);
                                          o.dir_x = float(q.dir.x);
                                          o.dir_y = float(q.dir.y);
                                          o.dir_z = float(q.dir.z);
                                          o.tnear = 0;
                                          o.tfar = INFINITY;
                                          o.time = 0;
                                          o.mask = ~0u;
                                          o.id = 0;
                                          o.flags = 0;
                                      }
                                      rtcOccluded1M(f.scene, &ctx, buf, unsigned(m),
                                                    sizeof(RTCRay));
                                      for (size_t i = 0; i < m; ++i) out[s + i] = buf[i].tfar < 0;
                                  }
                              });
        });
        benchmark::DoNotOptimize(out.data());
    }
    st.counters["Mrays/s"] = benchmark::Counter(double(rays.size()) * st.iterations() / 1e6,
                                                benchmark::Counter::kIsRate);
}

void args(benchmark::internal::Benchmark* b) {
    for (int s : {0, 1})
        for (int c : {1, 0})
            for (int t : {1, 2}) b->Args({s, c, t});
    b->ArgNames({"scene", "coherent", "threads"})
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->MinTime(0.5);
}

}  // namespace

BENCHMARK(BM_Interface)->Apply(args);
BENCHMARK(BM_EmbreeDirect)->Apply(args);
BENCHMARK_MAIN();
