// CGAL for one planar region: exact Boolean union of the region's polygons
// (Polygon_set_2 on an exact kernel), then a constrained Delaunay
// triangulation of the union's boundary refined by Ruppert/Shewchuk-style
// Delaunay refinement (CGAL 2D Conforming Triangulations and Meshes).
#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_set_2.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <unordered_map>

#include "core/polygon2.h"
#include "meshing/region_mesher.h"

namespace radsim {

namespace {

using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using EPolygon = CGAL::Polygon_2<EK>;
using EPwh = CGAL::Polygon_with_holes_2<EK>;
using EPolygonSet = CGAL::Polygon_set_2<EK>;

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Delaunay_mesh_vertex_base_2<K>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;

// Patch criteria for CGAL's Delaunay refinement (in place of
// Delaunay_mesh_size_criteria_2): a triangle must be split if its area exceeds
// the patch area or its longest edge exceeds twice the equilateral edge of that
// area; it is refined for shape (min angle, CGAL's B = sin²) only if its area is
// above 1/16 of the patch area. Features far narrower than a patch (window
// frames, mullions) thus keep a few thin patches instead of a cascade of tiny
// well-shaped ones, and large areas get well-shaped patches.
class PatchCriteria : public CGAL::Delaunay_mesh_size_criteria_2<CDT> {
    using Base = CGAL::Delaunay_mesh_size_criteria_2<CDT>;

  public:
    PatchCriteria(double aspect_bound, double max_area)
        : CGAL::Delaunay_mesh_criteria_2<CDT>(aspect_bound), Base(aspect_bound, 0), max_area_(max_area) {}

    class Is_bad : public Base::Is_bad {
      public:
        Is_bad(double B, double max_area, const CDT::Geom_traits& t)
            : Base::Is_bad(B, 0, t), max_area_(max_area), max_edge2_(4 * 4 * max_area / std::sqrt(3.0)) {}
        CGAL::Mesh_2::Face_badness operator()(const Base::Quality q) const {
            if (q.size() > 1) return CGAL::Mesh_2::IMPERATIVELY_BAD;
            return q.sine() < this->B ? CGAL::Mesh_2::BAD : CGAL::Mesh_2::NOT_BAD;
        }
        CGAL::Mesh_2::Face_badness operator()(const CDT::Face_handle& fh, Base::Quality& q) const {
            const K::Point_2& a = fh->vertex(0)->point();
            const K::Point_2& b = fh->vertex(1)->point();
            const K::Point_2& c = fh->vertex(2)->point();
            double e[3] = {CGAL::to_double(CGAL::squared_distance(b, c)), CGAL::to_double(CGAL::squared_distance(c, a)),
                           CGAL::to_double(CGAL::squared_distance(a, b))};
            std::sort(e, e + 3);
            double area = std::fabs(CGAL::to_double(CGAL::area(a, b, c)));
            q.second = std::max(area / max_area_, e[2] / max_edge2_);
            // Squared sine of the smallest angle, as CGAL computes it; small triangles pass.
            q.first = area * 16 > max_area_ ? (4 * area * area) / (e[2] * e[1]) : 1.0;
            return (*this)(q);
        }

      private:
        double max_area_, max_edge2_;
    };
    Is_bad is_bad_object() const { return Is_bad(this->bound(), max_area_, this->traits); }

  private:
    double max_area_;
};
using Criteria = PatchCriteria;
using Mesher = CGAL::Delaunay_mesher_2<CDT, Criteria>;

double ring_area(const Ring2& r) {
    double a = 0;
    for (size_t i = 0; i < r.size(); ++i) {
        const Vec2& p = r[i];
        const Vec2& q = r[(i + 1) % r.size()];
        a += p.x * q.y - q.x * p.y;
    }
    return 0.5 * a;
}

Ring2 to_ring(const EPolygon& p) {
    Ring2 r;
    for (auto v = p.vertices_begin(); v != p.vertices_end(); ++v)
        r.push_back({CGAL::to_double(v->x()), CGAL::to_double(v->y())});
    return r;
}

// Counter-clockwise simple polygons for CGAL's Boolean operations; a ring
// that is not simple becomes the triangles of a fan.
std::vector<EPolygon> simple_polygons(const std::vector<Ring2>& polygons) {
    std::vector<EPolygon> simple;
    for (const Ring2& r : polygons) {
        EPolygon p;
        for (const Vec2& v : r) p.push_back(EK::Point_2(v.x, v.y));
        if (p.size() < 3) continue;
        if (p.is_simple()) {
            if (p.orientation() == CGAL::CLOCKWISE) p.reverse_orientation();
            simple.push_back(std::move(p));
            continue;
        }
        for (size_t k = 1; k + 1 < r.size(); ++k) {
            EPolygon t;
            t.push_back(EK::Point_2(r[0].x, r[0].y));
            t.push_back(EK::Point_2(r[k].x, r[k].y));
            t.push_back(EK::Point_2(r[k + 1].x, r[k + 1].y));
            if (t.orientation() == CGAL::COLLINEAR) continue;
            if (t.orientation() == CGAL::CLOCKWISE) t.reverse_orientation();
            simple.push_back(std::move(t));
        }
    }
    return simple;
}

double pwh_area(const EPwh& p) {
    if (p.is_unbounded()) return 0;
    double a = std::fabs(CGAL::to_double(p.outer_boundary().area()));
    for (auto h = p.holes_begin(); h != p.holes_end(); ++h) a -= std::fabs(CGAL::to_double(h->area()));
    return a;
}

// Drops vertices that lie within `tol` of the chord of their neighbours
// (collinear remnants of slivers and T-junctions on a region's boundary).
Ring2 simplify(Ring2 r, double tol) {
    bool changed = true;
    while (changed && r.size() > 3) {
        changed = false;
        for (size_t i = 0; i < r.size() && r.size() > 3; ++i) {
            const Vec2& a = r[(i + r.size() - 1) % r.size()];
            const Vec2& v = r[i];
            const Vec2& b = r[(i + 1) % r.size()];
            double cx = b.x - a.x, cy = b.y - a.y, len = std::hypot(cx, cy);
            double dx = v.x - a.x, dy = v.y - a.y;
            double dist = len > 0 ? std::fabs(cx * dy - cy * dx) / len : std::hypot(dx, dy);
            double along = len > 0 ? (cx * dx + cy * dy) / (len * len) : 0;
            if (dist <= tol && along >= 0 && along <= 1) {
                r.erase(r.begin() + long(i));
                changed = true;
                --i;
            }
        }
    }
    return r;
}

// Faces inside the domain have odd nesting depth: flood from the infinite
// face, stepping one level deeper across each constrained edge.
void mark_domain(CDT& cdt) {
    for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->set_in_domain(false);
    if (cdt.dimension() < 2) return;  // no faces: nothing inside
    std::unordered_map<CDT::Face_handle, int> level;
    level.reserve(cdt.number_of_faces() * 2 + 8);
    std::deque<std::pair<CDT::Face_handle, int>> border{{cdt.infinite_face(), 0}};
    while (!border.empty()) {
        auto [start, depth] = border.front();
        border.pop_front();
        if (level.count(start)) continue;
        std::deque<CDT::Face_handle> queue{start};
        level[start] = depth;
        while (!queue.empty()) {
            CDT::Face_handle f = queue.front();
            queue.pop_front();
            for (int i = 0; i < 3; ++i) {
                CDT::Face_handle n = f->neighbor(i);
                if (level.count(n)) continue;
                if (cdt.is_constrained(CDT::Edge(f, i))) border.push_back({n, depth + 1});
                else {
                    level[n] = depth;
                    queue.push_back(n);
                }
            }
        }
    }
    for (auto& [f, d] : level)
        if (!cdt.is_infinite(f)) f->set_in_domain(d % 2 == 1);
}

double distance_to_rings(const std::vector<Ring2>& rings, const Vec2& p) {
    double best = HUGE_VAL;
    for (const Ring2& r : rings)
        for (size_t i = 0; i < r.size(); ++i) {
            const Vec2& a = r[i];
            const Vec2& b = r[(i + 1) % r.size()];
            double ex = b.x - a.x, ey = b.y - a.y, l2 = ex * ex + ey * ey;
            double t = l2 > 0 ? std::clamp(((p.x - a.x) * ex + (p.y - a.y) * ey) / l2, 0.0, 1.0) : 0.0;
            best = std::min(best, std::hypot(p.x - a.x - t * ex, p.y - a.y - t * ey));
        }
    return best;
}

// With contact edges inside the domain the nesting depth no longer says what
// is inside: each face asks the rings instead (its centroid).
void mark_by_rings(CDT& cdt, const std::vector<Ring2>& rings) {
    for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->set_in_domain(false);
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
        double x = 0, y = 0;
        for (int k = 0; k < 3; ++k) {
            x += f->vertex(k)->point().x() / 3;
            y += f->vertex(k)->point().y() / 3;
        }
        f->set_in_domain(inside_rings(rings, Vec2{x, y}));
    }
}

}  // namespace

RegionTriangles mesh_region(const std::vector<Ring2>& polygons, double max_area, double angle_bound,
                            double simplify_tol, const std::vector<std::array<Vec2, 2>>& contacts,
                            const std::vector<Ring2>& covered) {
    const double max_edge = std::sqrt(4 * max_area / std::sqrt(3.0));
    RegionTriangles out;
    // 1. Exact union (minus the covered part). Non-simple rings are split into fan triangles first.
    std::vector<EPolygon> simple = simple_polygons(polygons), cover = simple_polygons(covered);
    if (simple.empty()) return out;
    std::vector<Ring2> rings;
    try {
        EPolygonSet set;
        set.join(simple.begin(), simple.end());
        if (!cover.empty()) {
            double before = 0;
            std::vector<EPwh> whole;
            set.polygons_with_holes(std::back_inserter(whole));
            for (const EPwh& p : whole) before += pwh_area(p);
            EPolygonSet cut;
            cut.join(cover.begin(), cover.end());
            set.difference(cut);
            out.covered_area = before;  // minus what is left, below
        }
        std::vector<EPwh> pwh;
        set.polygons_with_holes(std::back_inserter(pwh));
        for (const EPwh& p : pwh) {
            if (p.is_unbounded()) continue;
            Ring2 outer = to_ring(p.outer_boundary());
            out.union_area += std::fabs(ring_area(outer));
            rings.push_back(simplify(outer, simplify_tol));
            for (auto h = p.holes_begin(); h != p.holes_end(); ++h) {
                Ring2 hole = to_ring(*h);
                out.union_area -= std::fabs(ring_area(hole));
                rings.push_back(simplify(hole, simplify_tol));
            }
        }
        if (!cover.empty()) out.covered_area = std::max(0.0, out.covered_area - out.union_area);
    } catch (const std::exception&) {
        // CGAL refused the input (a precondition failed): mesh the largest
        // polygon alone rather than fail; the region is reported as not refined.
        rings.clear();
        out.union_area = 0;
        out.covered_area = 0;
        out.refined = false;
        size_t best = 0;
        for (size_t k = 1; k < simple.size(); ++k)
            if (CGAL::to_double(simple[k].area()) > CGAL::to_double(simple[best].area())) best = k;
        rings.push_back(to_ring(simple[best]));
        out.union_area = std::fabs(ring_area(rings.back()));
    }
    for (const Ring2& r : rings)
        if (r.size() >= 3) out.boundary.push_back(r);
    if (out.boundary.empty()) return out;  // covered entirely, or nothing left after simplification
    // Contact edges well inside the domain (both ends, and the middle).
    std::vector<std::array<Vec2, 2>> inner;
    for (const auto& c : contacts) {
        const Vec2 mid{0.5 * (c[0].x + c[1].x), 0.5 * (c[0].y + c[1].y)};
        if (std::hypot(c[1].x - c[0].x, c[1].y - c[0].y) <= simplify_tol) continue;
        bool ok = true;
        for (const Vec2& p : {c[0], c[1], mid})
            ok = ok && inside_rings(out.boundary, p) && distance_to_rings(out.boundary, p) > simplify_tol;
        if (ok) inner.push_back(c);
    }
    out.contact_edges = inner.size();
    // 2. Constrained Delaunay triangulation of the boundary rings, refined.
    //    Small input angles can make the angle-bounded refinement cascade; when
    //    it exceeds a budget, refine by size only, and failing that keep the CDT.
    size_t boundary_vertices = 0;
    for (const Ring2& r : rings) boundary_vertices += r.size();
    double expected = out.union_area / (0.25 * max_edge * max_edge) + 1;
    size_t budget = size_t(8 * expected) + 4 * boundary_vertices + 16 * inner.size() + 64;
    CDT cdt;
    auto build = [&] {
        cdt.clear();
        for (const Ring2& r : rings) {
            if (r.size() < 3) continue;
            std::vector<K::Point_2> pts;
            for (const Vec2& v : r) pts.emplace_back(v.x, v.y);
            cdt.insert_constraint(pts.begin(), pts.end(), true);
        }
        mark_domain(cdt);
        if (inner.empty()) return;
        for (const auto& c : inner) cdt.insert_constraint(K::Point_2(c[0].x, c[0].y), K::Point_2(c[1].x, c[1].y));
        mark_by_rings(cdt, out.boundary);
    };
    auto refine = [&](double bound) {
        try {
            Mesher mesher(cdt, Criteria(bound, max_area));
            mesher.init(true);
            while (!mesher.is_refinement_done()) {
                mesher.step_by_step_refine_mesh();
                if (cdt.number_of_vertices() > budget) return false;
            }
            return true;
        } catch (const std::exception&) {
            return false;
        }
    };
    build();
    if (!refine(angle_bound)) {
        out.angle_bounded = false;
        build();
        if (!refine(0.0)) {
            out.refined = false;
            build();
        }
    }
    if (inner.empty()) mark_domain(cdt);
    else mark_by_rings(cdt, out.boundary);
    // 3. Export the domain's triangles.
    std::map<CDT::Vertex_handle, int> index;
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
        if (!f->is_in_domain()) continue;
        int ids[3];
        for (int k = 0; k < 3; ++k) {
            auto v = f->vertex(k);
            auto it = index.find(v);
            if (it == index.end()) {
                it = index.emplace(v, int(out.points.size())).first;
                out.points.push_back({v->point().x(), v->point().y()});
            }
            ids[k] = it->second;
        }
        out.tri.insert(out.tri.end(), ids, ids + 3);
    }
    return out;
}

}  // namespace radsim
