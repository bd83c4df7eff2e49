#include "solvers/hierarchical/hierarchy.h"

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "core/sampling.h"

namespace radsim {

namespace {
constexpr int kBins = 16;  // octahedral table: kBins x kBins directions

// Octahedral map of the unit sphere onto the square (Praun & Hoppe 2003).
int direction_bin(const Vec3& d) {
    const double s = std::fabs(d.x) + std::fabs(d.y) + std::fabs(d.z);
    double x = d.x / s, y = d.y / s;
    if (d.z < 0) {
        const double ox = x;
        x = (1 - std::fabs(y)) * (ox >= 0 ? 1 : -1);
        y = (1 - std::fabs(ox)) * (y >= 0 ? 1 : -1);
    }
    const int i = std::clamp(int((x + 1) * 0.5 * kBins), 0, kBins - 1);
    const int j = std::clamp(int((y + 1) * 0.5 * kBins), 0, kBins - 1);
    return j * kBins + i;
}

Vec3 bin_direction(int b) {
    double x = ((b % kBins) + 0.5) / kBins * 2 - 1, y = ((b / kBins) + 0.5) / kBins * 2 - 1;
    const double z = 1 - std::fabs(x) - std::fabs(y);
    if (z < 0) {
        const double ox = x;
        x = (1 - std::fabs(y)) * (ox >= 0 ? 1 : -1);
        y = (1 - std::fabs(ox)) * (y >= 0 ? 1 : -1);
    }
    return normalize(Vec3{x, y, z});
}

Vec3 centroid(const Vec3* v) { return (v[0] + v[1] + v[2]) * (1.0 / 3.0); }

void set_surface_bounds(HNode& n) {
    n.centre = centroid(n.v);
    n.box = Box3{};
    n.radius = 0;
    for (const Vec3& p : n.v) {
        n.box.extend(p);
        n.radius = std::max(n.radius, length(p - n.centre));
    }
}
}  // namespace

Hierarchy::Hierarchy(const PatchMesh& coarse) : coarse_(coarse) {
    const size_t n = coarse.size();
    nodes.resize(n);
    for (size_t p = 0; p < n; ++p) {
        HNode& e = nodes[p];
        e.root = int(p);
        for (int k = 0; k < 3; ++k) e.v[k] = coarse.vertex(uint32_t(p), k);
        e.area = coarse.area[p];
        set_surface_bounds(e);
    }
    for (size_t p = 0; p < n; ++p)
        if (coarse.twin[p] >= 0) {
            nodes[p].twin = uint32_t(coarse.twin[p]);
            nodes[size_t(coarse.twin[p])].twin = uint32_t(p);
        }
    order.resize(n);
    for (size_t p = 0; p < n; ++p) order[p] = int(p);
    if (n == 0) return;
    build_clusters();
    position_.resize(n);
    order_cdf_.assign(n + 1, 0.0);
    for (size_t k = 0; k < n; ++k) {
        position_[size_t(order[k])] = uint32_t(k);
        order_cdf_[k + 1] = order_cdf_[k] + coarse.area[size_t(order[k])];
    }
    // Cluster bounds, centres and projected-area tables, children first (they
    // have larger ids than their parents).
    table_of_.assign(nodes.size(), kNoNode);
    for (uint32_t c = top_; c < nodes.size(); ++c) {
        table_of_[c] = uint32_t(table_.size());
        table_.resize(table_.size() + kBins * kBins, 0.0f);
    }
    std::vector<Vec3> dirs(kBins * kBins);
    for (int b = 0; b < kBins * kBins; ++b) dirs[size_t(b)] = bin_direction(b);
    for (uint32_t c = uint32_t(nodes.size()); c-- > top_;) {
        HNode& k = nodes[c];
        float* t = &table_[table_of_[c]];
        Vec3 weighted{0, 0, 0};
        k.area = 0;
        k.box = Box3{};
        if (k.children == 0) {
            for (uint32_t i = k.first; i < k.last; ++i) {
                const size_t e = size_t(order[i]);
                const Vec3& ne = coarse.normal[e];
                for (int b = 0; b < kBins * kBins; ++b)
                    t[b] += float(coarse.area[e] * std::max(0.0, dot(ne, dirs[size_t(b)])));
                weighted = weighted + nodes[e].centre * coarse.area[e];
                k.area += coarse.area[e];
                k.box.extend(nodes[e].box);
            }
        } else {
            for (uint32_t ch = k.child; ch < k.child + k.children; ++ch) {
                const float* tc = &table_[table_of_[ch]];
                for (int b = 0; b < kBins * kBins; ++b) t[b] += tc[b];
                weighted = weighted + nodes[ch].centre * nodes[ch].area;
                k.area += nodes[ch].area;
                k.box.extend(nodes[ch].box);
            }
        }
        k.centre = k.area > 0 ? weighted * (1.0 / k.area) : (k.box.lo + k.box.hi) * 0.5;
        // The bounding sphere about the centre holds the box.
        const Vec3 far = vmax(k.box.hi - k.centre, k.centre - k.box.lo);
        k.radius = length(far);
    }
}

void Hierarchy::build_clusters() {
    // Top down, breadth first: a cluster's two children get consecutive ids,
    // larger than their parent's.
    auto make = [&](uint32_t id, uint32_t first, uint32_t last, uint32_t parent) {
        HNode& k = nodes[id];
        k.cluster = true;
        k.parent = parent;
        k.first = first;
        k.last = last;
        ++clusters_;
    };
    top_ = uint32_t(nodes.size());
    nodes.emplace_back();
    make(top_, 0, uint32_t(order.size()), kNoNode);
    std::vector<uint32_t> work{top_};
    constexpr uint32_t kLeafSize = 4;
    while (!work.empty()) {
        const uint32_t id = work.back();
        work.pop_back();
        const uint32_t first = nodes[id].first, last = nodes[id].last;
        if (last - first <= kLeafSize) continue;
        // Median split of the element centroids along the longest axis of their box.
        Box3 cb;
        for (uint32_t i = first; i < last; ++i) cb.extend(nodes[size_t(order[i])].centre);
        const Vec3 ext = cb.hi - cb.lo;
        const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
        auto coord = [&](int e) {
            const Vec3& c = nodes[size_t(e)].centre;
            return axis == 0 ? c.x : axis == 1 ? c.y : c.z;
        };
        const uint32_t mid = first + (last - first) / 2;
        std::nth_element(order.begin() + first, order.begin() + mid, order.begin() + last,
                         [&](int a, int b) {
                             const double ca = coord(a), cb2 = coord(b);
                             return ca < cb2 || (ca == cb2 && a < b);
                         });
        const uint32_t left = uint32_t(nodes.size());
        nodes.resize(nodes.size() + 2);
        make(left, first, mid, id);
        make(left + 1, mid, last, id);
        nodes[id].child = left;
        nodes[id].children = 2;
        work.push_back(left + 1);
        work.push_back(left);
    }
}

void Hierarchy::set_rooms(const std::vector<int>& element_room) {
    element_room_ = element_room;
    cluster_room_.assign(nodes.size(), -1);
    if (std::all_of(element_room.begin(), element_room.end(), [](int r) { return r < 0; })) {
        element_room_.clear();
        return;
    }
    for (size_t c = 0; c < nodes.size(); ++c) {
        const HNode& k = nodes[c];
        if (!k.cluster || k.first >= k.last) continue;
        const int room = element_room_[size_t(order[k.first])];
        bool same = room >= 0;
        for (uint32_t i = k.first + 1; same && i < k.last; ++i)
            same = element_room_[size_t(order[i])] == room;
        cluster_room_[c] = same ? room : -1;
    }
}

void Hierarchy::split(uint32_t n) {
    if (nodes[n].cluster || nodes[n].children > 0) return;
    auto split_one = [&](uint32_t id) {
        const uint32_t first = uint32_t(nodes.size());
        nodes.resize(nodes.size() + 4);
        HNode& p = nodes[id];
        const Vec3 a = p.v[0], b = p.v[1], c = p.v[2];
        const Vec3 ab = (a + b) * 0.5, bc = (b + c) * 0.5, ca = (c + a) * 0.5;
        const Vec3 tris[4][3] = {{a, ab, ca}, {ab, b, bc}, {ca, bc, c}, {ab, bc, ca}};
        p.child = first;
        p.children = 4;
        for (int k = 0; k < 4; ++k) {
            HNode& ch = nodes[first + uint32_t(k)];
            ch.parent = id;
            ch.level = uint8_t(p.level + 1);
            ch.root = p.root;
            ch.area = p.area * 0.25;
            for (int j = 0; j < 3; ++j) ch.v[j] = tris[k][j];
            set_surface_bounds(ch);
        }
        return first;
    };
    const uint32_t f = split_one(n);
    RADSIM_DCHECK(nodes[f].root == nodes[n].root && nodes[f + 3].parent == n,
                  "a split element's four children follow it");
    const uint32_t t = nodes[n].twin;
    if (t == kNoNode) return;
    const uint32_t g = split_one(t);
    // Pair each child with the twin child over the same triangle (same centroid).
    for (uint32_t i = f; i < f + 4; ++i) {
        uint32_t best = g;
        double d = HUGE_VAL;
        for (uint32_t j = g; j < g + 4; ++j) {
            const double dj = length2(nodes[i].centre - nodes[j].centre);
            if (dj < d) d = dj, best = j;
        }
        nodes[i].twin = best;
        nodes[best].twin = i;
    }
}

double Hierarchy::projected_area(uint32_t n, const Vec3& d) const {
    const HNode& k = nodes[n];
    if (!k.cluster) return k.area * std::max(0.0, dot(normal(n), d));
    return double(table_[table_of_[n] + uint32_t(direction_bin(d))]);
}

Vec3 Hierarchy::sample(uint32_t n, double u0, double u1, double u2, int* element) const {
    const HNode& k = nodes[n];
    if (!k.cluster) {
        if (element) *element = k.root;
        return triangle_point(k.v[0], k.v[1], k.v[2], u1, u2);
    }
    const double lo = order_cdf_[k.first], hi = order_cdf_[k.last];
    const double target = lo + u0 * (hi - lo);
    auto it =
        std::upper_bound(order_cdf_.begin() + k.first + 1, order_cdf_.begin() + k.last + 1, target);
    const size_t i = std::min(size_t(it - order_cdf_.begin()) - 1, size_t(k.last) - 1);
    const int e = order[i];
    if (element) *element = e;
    const HNode& el = nodes[size_t(e)];
    return triangle_point(el.v[0], el.v[1], el.v[2], u1, u2);
}

}  // namespace radsim
