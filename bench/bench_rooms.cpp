// `radsim bench rooms`: a building of N closed lit rooms, each the copy of
// one 4 x 4 x 3 m room (walls, floor and ceiling 0.6, a desk 0.4, a 0.6 m
// ceiling lamp, a 4 x 4 work-plane grid at 0.8 m), on a grid 0.3 m apart.
// Light stays in its room, so each copy should cost what the one room costs
// and read what it reads: the study of issue 17's scale claim. For each mesh
// (uniform, hierarchical) and each N, a full pipeline at default settings;
// time, peak memory, patches (leaves) and links against N as least-squares
// log-log slopes, and every room's sensors against the one room's. Table:
// OUT/rooms.csv.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "bench/bench.h"
#include "bench/bench_util.h"
#include "core/photometry.h"
#include "pipeline/pipeline.h"

namespace radsim {

namespace {

Scene tiled_rooms(int n) {
    Scene s;
    s.name = "rooms-" + std::to_string(n);
    Material wall, desk, lamp;
    wall.name = "wall";
    wall.reflectance = Rgb(0.6);
    desk.name = "desk";
    desk.reflectance = Rgb(0.4);
    lamp.name = "lamp";
    lamp.exitance = Rgb(50.0 / 0.36);  // 50 W from each lamp (not a flux shared by all)
    const int w = s.add_material(wall), d = s.add_material(desk), l = s.add_material(lamp);
    const int cols = int(std::ceil(std::sqrt(double(n))));
    for (int k = 0; k < n; ++k) {
        const Vec3 o{(k % cols) * 4.3, (k / cols) * 4.3, 0};
        s.add_box(o, o + Vec3(4, 4, 3), w, true, "room");
        s.add_box(o + Vec3(0.8, 0.8, 0), o + Vec3(1.6, 2.0, 0.75), d, false, "desk");
        InputPolygon p;
        p.vertices = {o + Vec3(1.7, 1.7, 2.99), o + Vec3(1.7, 2.3, 2.99), o + Vec3(2.3, 2.3, 2.99),
                      o + Vec3(2.3, 1.7, 2.99)};  // facing down
        p.material = l;
        p.origin = "lamp";
        s.add_polygon(p);
        SensorSet set;
        set.name = "room-" + std::to_string(k);
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 4; ++i)
                set.points.push_back(
                    {o + Vec3(0.875 + 0.75 * i, 0.875 + 0.75 * j, 0.8), {0, 0, 1}});
        s.sensor_sets.push_back(set);
    }
    return s;
}

}  // namespace

int bench_rooms(const std::string& out, const std::vector<int>& rooms,
                const std::vector<bool>& meshes) {
    using namespace bench;
    std::ofstream csv(out + "/rooms.csv");
    csv << "mesh,rooms,patches,input_elements,links,time_s,links_s,solve_s,sensors_s,memory_mb,"
           "room_mean_dev,point_worst_dev\n";
    std::printf("%-12s %6s %9s %8s %11s %8s %8s %8s %8s %8s %9s %9s\n", "mesh", "rooms", "patches",
                "inputs", "links", "total_s", "links_s", "solve_s", "sens_s", "mem_MB", "room_dev",
                "point_dev");
    for (const bool hierarchical : meshes) {
        const char* mesh = hierarchical ? "hierarchical" : "uniform";
        std::vector<double> one;  // the single room's lux, point by point
        std::vector<double> ns, patches, times, memory, links;
        for (const int n : rooms) {
            const Scene scene = tiled_rooms(n);
            RunOptions ro;
            ro.settings = scene.settings;
            ro.settings.hierarchical = hierarchical;
            ro.memory_limit = 16e9;
            const double rss0 = reset_peak_memory();
            const double t0 = now();
            RunResult r;
            run_pipeline(scene, ro, r);
            const double t = now() - t0, mem = peak_memory_bytes() - rss0;
            auto stage = [&](const char* s) {
                for (auto& [k, v] : r.timings)
                    if (k == s) return v;
                return 0.0;
            };
            // Every room against the one room: the largest deviation of a
            // room's mean, and of a point.
            double room_dev = 0, point_dev = 0;
            if (one.empty())
                for (const SensorReading& x : r.sensors[0])
                    one.push_back(to_photometric(x.total()));
            for (const auto& set : r.sensors) {
                double mean = 0, ref = 0;
                for (size_t k = 0; k < set.size() && k < one.size(); ++k) {
                    const double lux = to_photometric(set[k].total());
                    mean += lux;
                    ref += one[k];
                    point_dev = std::max(point_dev, std::fabs(lux / one[k] - 1));
                }
                room_dev = std::max(room_dev, std::fabs(mean / ref - 1));
            }
            const size_t n_links = hierarchical ? r.hierarchy.links : size_t(r.ff.G.nonZeros());
            const size_t inputs = hierarchical ? r.hierarchy.input_elements : r.mesh.size();
            std::printf("%-12s %6d %9zu %8zu %11zu %8.1f %8.1f %8.1f %8.1f %8.0f %8.2f%% %8.2f%%\n",
                        mesh, n, r.mesh.size(), inputs, n_links, t, stage("form_factors"),
                        stage("solve"), stage("sensors"), mem / 1e6, 100 * room_dev,
                        100 * point_dev);
            if (hierarchical) {
                const HierarchicalStats& h = r.hierarchy;
                std::printf(
                    "  %zu links estimated (%zu kept: %zu from clusters, %zu partly visible), %zu "
                    "culled, %llu rays, %d passes; links %.1f s, coverage %.1f s\n",
                    h.links_estimated, h.links, h.cluster_links, h.partial_links, h.culled_links,
                    (unsigned long long)h.rays, h.passes, h.link_seconds, h.coverage_seconds);
            }
            std::fflush(stdout);
            csv << mesh << "," << n << "," << r.mesh.size() << "," << inputs << "," << n_links
                << "," << t << "," << stage("form_factors") << "," << stage("solve") << ","
                << stage("sensors") << "," << mem / 1e6 << "," << room_dev << "," << point_dev
                << "\n";
            ns.push_back(n);
            patches.push_back(double(r.mesh.size()));
            times.push_back(t);
            memory.push_back(std::max(mem, 1.0));
            links.push_back(double(std::max<size_t>(n_links, 1)));
        }
        if (ns.size() > 1)
            std::printf(
                "%s: %d to %d rooms: patches ~ N^%.2f, links ~ N^%.2f, time ~ N^%.2f, peak "
                "memory ~ N^%.2f\n",
                mesh, rooms.front(), rooms.back(), loglog_slope(ns, patches),
                loglog_slope(ns, links), loglog_slope(ns, times), loglog_slope(ns, memory));
    }
    std::printf("wrote %s/rooms.csv\n", out.c_str());
    return 0;
}

}  // namespace radsim
