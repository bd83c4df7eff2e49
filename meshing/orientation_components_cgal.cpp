// Step 1 of the orientation repair (orientation_repair.h): the input polygons
// as one polygon soup, made consistent per connected component by CGAL's
// orient_polygon_soup (Guéziec, Taubin, Lazarus & Horn 2001, "Cutting and
// stitching"). It reverses polygons to agree with their neighbours and, where
// no consistent manifold exists (an edge of three or more polygons, a
// vertex whose link is not a disk, a Möbius-like band), duplicates points
// there: a duplicated point separates the polygons around it, so the
// components are found afterwards on the soup as CGAL left it.
// The only CGAL header of the repair: this file takes most of its build time.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>

#include <array>
#include <map>
#include <numeric>
#include <unordered_map>

#include "meshing/orientation_repair.h"

namespace radsim {

namespace {

using Point = CGAL::Exact_predicates_inexact_constructions_kernel::Point_3;
namespace PMP = CGAL::Polygon_mesh_processing;

// Notes which polygons CGAL reversed (the visitor is copied, so it points).
struct ReversalVisitor : PMP::Default_orientation_visitor {
    std::vector<uint8_t>* reversed = nullptr;
    void polygon_orientation_reversed(std::size_t p) { (*reversed)[p] ^= 1; }
};

int find(std::vector<int>& parent, int x) {
    while (parent[size_t(x)] != x) x = parent[size_t(x)] = parent[size_t(parent[size_t(x)])];
    return x;
}

}  // namespace

SoupComponents consistent_components(const std::vector<InputPolygon>& polygons) {
    const size_t n = polygons.size();
    // The soup: points equal to the bit are one point (an OBJ's shared
    // vertices, a box's corners); a polygon that repeats a point is no
    // polygon of a surface and stays alone.
    std::vector<Point> points;
    std::map<std::array<double, 3>, size_t> point_id;
    std::vector<std::vector<std::size_t>> soup;
    std::vector<size_t> soup_polygon;  // soup index -> scene polygon
    for (size_t p = 0; p < n; ++p) {
        std::vector<std::size_t> ids;
        for (const Vec3& v : polygons[p].vertices) {
            auto [it, added] = point_id.try_emplace({v.x, v.y, v.z}, points.size());
            if (added) points.emplace_back(v.x, v.y, v.z);
            if (ids.empty() || ids.back() != it->second) ids.push_back(it->second);
        }
        while (ids.size() > 1 && ids.front() == ids.back()) ids.pop_back();
        std::vector<std::size_t> sorted = ids;
        std::sort(sorted.begin(), sorted.end());
        if (ids.size() < 3 || std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
            continue;
        soup.push_back(std::move(ids));
        soup_polygon.push_back(p);
    }

    std::vector<uint8_t> soup_reversed(soup.size(), 0);
    ReversalVisitor visitor;
    visitor.reversed = &soup_reversed;
    PMP::orient_polygon_soup(points, soup, CGAL::parameters::visitor(visitor));

    // Components over the edges CGAL left manifold: directed edge (a, b) of
    // one polygon against (b, a) of exactly one other. An edge without such a
    // partner is a border, and its component is open.
    std::unordered_map<uint64_t, std::vector<int>> edges;
    auto key = [](size_t a, size_t b) { return (uint64_t(a) << 32) | uint64_t(b); };
    for (size_t s = 0; s < soup.size(); ++s)
        for (size_t k = 0; k < soup[s].size(); ++k)
            edges[key(soup[s][k], soup[s][(k + 1) % soup[s].size()])].push_back(int(s));
    std::vector<int> parent(soup.size());
    std::iota(parent.begin(), parent.end(), 0);
    std::vector<uint8_t> border(soup.size(), 0);
    for (size_t s = 0; s < soup.size(); ++s)
        for (size_t k = 0; k < soup[s].size(); ++k) {
            const size_t a = soup[s][k], b = soup[s][(k + 1) % soup[s].size()];
            auto twin = edges.find(key(b, a));
            if (twin == edges.end() || twin->second.size() != 1 || edges[key(a, b)].size() != 1) {
                border[s] = 1;
                continue;
            }
            const int r1 = find(parent, int(s)), r2 = find(parent, twin->second[0]);
            if (r1 != r2) parent[size_t(std::max(r1, r2))] = std::min(r1, r2);
        }

    SoupComponents out;
    out.component.assign(n, -1);
    out.reversed.assign(n, 0);
    std::vector<int> root_component(soup.size(), -1);
    for (size_t s = 0; s < soup.size(); ++s) {
        const int root = find(parent, int(s));
        if (root_component[size_t(root)] < 0) {
            root_component[size_t(root)] = int(out.closed.size());
            out.closed.push_back(1);
        }
        const int c = root_component[size_t(root)];
        if (border[s]) out.closed[size_t(c)] = 0;
        out.component[soup_polygon[s]] = c;
        out.reversed[soup_polygon[s]] = soup_reversed[s];
    }
    // What the soup left out is a component of its own, open.
    for (size_t p = 0; p < n; ++p)
        if (out.component[p] < 0) {
            out.component[p] = int(out.closed.size());
            out.closed.push_back(0);
        }
    return out;
}

}  // namespace radsim
