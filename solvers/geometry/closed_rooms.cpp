#include "solvers/geometry/closed_rooms.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>

#include "core/polygon2.h"

namespace radsim {

namespace {

struct Plane {
    Vec3 n;  // towards the room's inside
    double d = 0;
};

int find(std::vector<int>& parent, int x) {
    while (parent[size_t(x)] != x) x = parent[size_t(x)] = parent[size_t(parent[size_t(x)])];
    return x;
}

}  // namespace

ClosedRooms::ClosedRooms(const PatchMesh& mesh, double eps) {
    room_of_.assign(mesh.size(), -1);
    const size_t R = mesh.region_rings.size();
    if (R == 0 || mesh.size() == 0) return;
    std::vector<uint8_t> usable(R, 0);
    for (size_t p = 0; p < mesh.size(); ++p)
        if (size_t(mesh.region[p]) < R) usable[size_t(mesh.region[p])] = 1;
    for (size_t p = 0; p < mesh.size(); ++p)
        if (mesh.clear(p) && size_t(mesh.region[p]) < R) usable[size_t(mesh.region[p])] = 0;

    // The pieces are the rings: a region joins every coplanar surface of one
    // material (the floors of a row of rooms are one region), so rooms are
    // found ring by ring. A hole belongs to the outer ring around it.
    struct Ring {
        int region;
        const std::vector<Vec3>* points;
    };
    std::vector<Ring> rings;
    std::vector<Vec3> region_normal(R);
    for (size_t r = 0; r < R; ++r) {
        if (!usable[r]) continue;
        for (const auto& ring : mesh.region_rings[r])
            for (size_t i = 0; i < ring.size(); ++i)
                region_normal[r] += cross(ring[i], ring[(i + 1) % ring.size()]);
        const double len = length(region_normal[r]);
        if (!(len > 0)) continue;
        region_normal[r] = region_normal[r] / len;
        for (const auto& ring : mesh.region_rings[r])
            if (ring.size() >= 3) rings.push_back({int(r), &ring});
    }
    const size_t n = rings.size();
    std::vector<std::vector<int>> of_region(R);
    for (size_t k = 0; k < n; ++k) of_region[size_t(rings[k].region)].push_back(int(k));
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    // Holes (wound against the region's normal) join the outer ring around them.
    for (size_t k = 0; k < n; ++k) {
        const std::vector<Vec3>& ring = *rings[k].points;
        const Vec3& nr = region_normal[size_t(rings[k].region)];
        Vec3 own;
        for (size_t i = 0; i < ring.size(); ++i) own += cross(ring[i], ring[(i + 1) % ring.size()]);
        if (dot(own, nr) >= 0) continue;
        Vec3 t, b;
        orthonormal_basis(nr, t, b);
        auto flat = [&](const std::vector<Vec3>& r3) {
            std::vector<std::vector<Vec2>> out(1);
            for (const Vec3& v : r3) out[0].push_back({dot(v, t), dot(v, b)});
            return out;
        };
        const Vec2 probe{dot(ring[0], t), dot(ring[0], b)};
        for (int j : of_region[size_t(rings[k].region)])
            if (size_t(j) != k && inside_rings(flat(*rings[size_t(j)].points), probe))
                parent[size_t(find(parent, int(k)))] = find(parent, j);
    }
    // The rings' edges, by their ends on a grid of the tolerance (ends that
    // are one point in the input are one point here: the mesher gives the
    // rings the input's coordinates).
    using Point = std::array<long long, 3>;
    auto point = [&](const Vec3& v) {
        return Point{std::llround(v.x / eps), std::llround(v.y / eps), std::llround(v.z / eps)};
    };
    std::map<std::pair<Point, Point>, std::vector<int>> edges;
    for (size_t k = 0; k < n; ++k) {
        const std::vector<Vec3>& ring = *rings[k].points;
        for (size_t i = 0; i < ring.size(); ++i) {
            Point a = point(ring[i]), b = point(ring[(i + 1) % ring.size()]);
            if (a == b) continue;
            if (b < a) std::swap(a, b);
            edges[{a, b}].push_back(int(k));
        }
    }
    // Rings joined by their shared edges; a set is closed when each of its
    // edges belongs to exactly two of its rings.
    for (const auto& [e, on] : edges)
        for (size_t k = 1; k < on.size(); ++k)
            parent[size_t(find(parent, on[k]))] = find(parent, on[0]);
    std::vector<uint8_t> open(n, 0);
    for (const auto& [e, on] : edges)
        if (on.size() != 2 || on[0] == on[1]) open[size_t(find(parent, on[0]))] = 1;
    std::map<int, std::vector<int>> sets;
    for (size_t k = 0; k < n; ++k)
        if (!open[size_t(find(parent, int(k)))]) sets[find(parent, int(k))].push_back(int(k));

    // Convex: every vertex of the set on one side of each ring's plane (that
    // side is the inside).
    std::vector<std::vector<Plane>> planes;
    for (const auto& [root, members] : sets) {
        if (members.size() < 4) continue;
        std::vector<Vec3> vertices;
        for (int k : members)
            vertices.insert(vertices.end(), rings[size_t(k)].points->begin(),
                            rings[size_t(k)].points->end());
        std::vector<Plane> room;
        bool convex = true;
        for (int k : members) {
            const Vec3 nr = region_normal[size_t(rings[size_t(k)].region)];
            const double d = dot(nr, (*rings[size_t(k)].points)[0]);
            double lo = HUGE_VAL, hi = -HUGE_VAL;
            for (const Vec3& v : vertices) {
                lo = std::min(lo, dot(nr, v) - d);
                hi = std::max(hi, dot(nr, v) - d);
            }
            if (lo >= -eps && hi > eps) {
                room.push_back({nr, d});
            } else if (hi <= eps && lo < -eps) {
                room.push_back({-nr, -d});
            } else {
                convex = false;
                break;
            }
        }
        if (!convex) continue;
        Box3 box;
        for (const Vec3& v : vertices) box.extend(v);
        box.lo = box.lo - Vec3(eps, eps, eps);
        box.hi = box.hi + Vec3(eps, eps, eps);
        boxes_.push_back(box);
        planes.push_back(std::move(room));
    }
    if (boxes_.empty()) return;

    // Each patch: the smallest room holding its triangle and facing it.
    const BoxTree tree(boxes_);
    const double tol = 4 * eps, ahead = 16 * eps;
    for (size_t p = 0; p < mesh.size(); ++p) {
        Box3 tri;
        for (int k = 0; k < 3; ++k) tri.extend(mesh.vertex(uint32_t(p), k));
        const Vec3 front = mesh.centroid[p] + mesh.normal[p] * ahead;
        double best = HUGE_VAL;
        tree.any([&](const Box3& b) { return b.overlaps(tri); },
                 [&](int room) {
                     const Box3& b = boxes_[size_t(room)];
                     for (const Plane& pl : planes[size_t(room)]) {
                         if (dot(pl.n, front) <= pl.d + tol) return false;
                         for (int k = 0; k < 3; ++k)
                             if (dot(pl.n, mesh.vertex(uint32_t(p), k)) < pl.d - tol) return false;
                     }
                     const Vec3 e = b.hi - b.lo;
                     if (e.x * e.y * e.z < best) {
                         best = e.x * e.y * e.z;
                         room_of_[p] = room;
                     }
                     return false;
                 });
    }
}

}  // namespace radsim
