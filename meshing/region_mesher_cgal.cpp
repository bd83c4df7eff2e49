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
#include <CGAL/exceptions.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <string>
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
        : CGAL::Delaunay_mesh_criteria_2<CDT>(aspect_bound),
          Base(aspect_bound, 0),
          max_area_(max_area) {}

    class Is_bad : public Base::Is_bad {
      public:
        Is_bad(double B, double max_area, const CDT::Geom_traits& t)
            : Base::Is_bad(B, 0, t),
              max_area_(max_area),
              max_edge2_(4 * 4 * max_area / std::sqrt(3.0)) {}
        CGAL::Mesh_2::Face_badness operator()(const Base::Quality q) const {
            if (q.size() > 1) return CGAL::Mesh_2::IMPERATIVELY_BAD;
            return q.sine() < this->B ? CGAL::Mesh_2::BAD : CGAL::Mesh_2::NOT_BAD;
        }
        CGAL::Mesh_2::Face_badness operator()(const CDT::Face_handle& fh, Base::Quality& q) const {
            const K::Point_2& a = fh->vertex(0)->point();
            const K::Point_2& b = fh->vertex(1)->point();
            const K::Point_2& c = fh->vertex(2)->point();
            double e[3] = {CGAL::to_double(CGAL::squared_distance(b, c)),
                           CGAL::to_double(CGAL::squared_distance(c, a)),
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
    for (auto h = p.holes_begin(); h != p.holes_end(); ++h)
        a -= std::fabs(CGAL::to_double(h->area()));
    return a;
}

// Drops vertices that lie within `tol` of the chord of their neighbours
// (collinear remnants of slivers and T-junctions on a region's boundary),
// except where that would make the rings cross: the chord would pass over a
// point of `others` (the vertices of every ring, sorted by x) inside the
// triangle of the vertex and its neighbours, or cut a point off that lies on
// the two edges it replaces where the vertex is convex (the region lies to
// the left of every ring). A hole that touches the outer ring at a convex
// vertex thus keeps touching it there instead of poking through the chord.
// `others` holds the vertices of the other rings (ring index, point), sorted
// by x; the ring's own are its current ones.
Ring2 simplify(Ring2 r, double tol, size_t ring,
               const std::vector<std::pair<size_t, Vec2>>& others) {
    bool in_own = false;
    auto blocked = [&](const Vec2& a, const Vec2& v, const Vec2& b) {
        const K::Point_2 A(a.x, a.y), V(v.x, v.y), B(b.x, b.y);
        const CGAL::Orientation o = CGAL::orientation(A, V, B);
        if (o == CGAL::COLLINEAR) return false;  // the boundary does not move
        const double x0 = std::min({a.x, v.x, b.x}), x1 = std::max({a.x, v.x, b.x});
        const double y0 = std::min({a.y, v.y, b.y}), y1 = std::max({a.y, v.y, b.y});
        // p in the triangle, where the chord would make the rings cross.
        auto crosses = [&](const Vec2& p) {
            if (p.x < x0 || p.x > x1 || p.y < y0 || p.y > y1) return false;
            if ((p.x == a.x && p.y == a.y) || (p.x == b.x && p.y == b.y) ||
                (p.x == v.x && p.y == v.y && in_own))
                return false;
            const K::Point_2 P(p.x, p.y);
            const CGAL::Orientation s1 = CGAL::orientation(A, V, P),
                                    s2 = CGAL::orientation(V, B, P),
                                    s3 = CGAL::orientation(B, A, P);
            if (s1 == -o || s2 == -o || s3 == -o) return false;  // outside the triangle
            return (s1 == o && s2 == o && s3 == o) ||
                   (o == CGAL::LEFT_TURN && s3 != CGAL::COLLINEAR);
        };
        auto first = std::lower_bound(
            others.begin(), others.end(), x0,
            [](const std::pair<size_t, Vec2>& e, double x) { return e.second.x < x; });
        in_own = false;
        for (auto it = first; it != others.end() && it->second.x <= x1; ++it)
            if (it->first != ring && crosses(it->second)) return true;
        in_own = true;  // the ring's own copy of v is v
        for (const Vec2& p : r)
            if (crosses(p)) return true;
        return false;
    };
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
            if (dist <= tol && along >= 0 && along <= 1 && !blocked(a, v, b)) {
                r.erase(r.begin() + long(i));
                changed = true;
                --i;
            }
        }
    }
    return r;
}

double ring_perimeter(const Ring2& r) {
    double p = 0;
    for (size_t i = 0; i < r.size(); ++i)
        p += std::hypot(r[(i + 1) % r.size()].x - r[i].x, r[(i + 1) % r.size()].y - r[i].y);
    return p;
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
                if (cdt.is_constrained(CDT::Edge(f, i)))
                    border.push_back({n, depth + 1});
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

// The point of segment (a, b) nearest to p; `t` its parameter along a -> b.
Vec2 closest_on_segment(const Vec2& p, const Vec2& a, const Vec2& b, double& t) {
    const double ex = b.x - a.x, ey = b.y - a.y, l2 = ex * ex + ey * ey;
    t = l2 > 0 ? std::clamp(((p.x - a.x) * ex + (p.y - a.y) * ey) / l2, 0.0, 1.0) : 0.0;
    return {a.x + t * ex, a.y + t * ey};
}

double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
    double t;
    const Vec2 q = closest_on_segment(p, a, b, t);
    return std::hypot(p.x - q.x, p.y - q.y);
}

double distance_to_rings(const std::vector<Ring2>& rings, const Vec2& p) {
    double best = HUGE_VAL;
    for (const Ring2& r : rings)
        for (size_t i = 0; i < r.size(); ++i)
            best = std::min(best, point_segment_distance(p, r[i], r[(i + 1) % r.size()]));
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

// A stretch of a contact edge inside the domain; an end flagged `on` lies on
// the domain's boundary (a ring vertex, or a point of a ring edge).
struct Piece {
    Vec2 p[2];
    bool on[2];
    double length() const { return std::hypot(p[1].x - p[0].x, p[1].y - p[0].y); }
};

// The stretches of the contact segments between their crossings with the
// boundary whose middle lies inside the domain, more than `tol` from the
// boundary: a wall through a slab runs on to the slab's edge. An end within
// `tol` of the boundary is put on it, at the ring's vertex if one is that near.
std::vector<Piece> clip_contacts(const std::vector<Ring2>& rings,
                                 const std::vector<std::array<Vec2, 2>>& contacts, double tol) {
    auto cross2 = [](double ax, double ay, double bx, double by) { return ax * by - ay * bx; };
    // p put on the boundary: the nearest point of the nearest ring edge, or its vertex within tol.
    auto onto_boundary = [&](const Vec2& p, Vec2& q) {
        double best = HUGE_VAL;
        for (const Ring2& r : rings)
            for (size_t i = 0; i < r.size(); ++i) {
                const Vec2 &a = r[i], &b = r[(i + 1) % r.size()];
                double t;
                const Vec2 f = closest_on_segment(p, a, b, t);
                const double d = std::hypot(p.x - f.x, p.y - f.y);
                if (d < best) {
                    best = d;
                    const double len = std::hypot(b.x - a.x, b.y - a.y), along = t * len;
                    q = along <= tol ? a : len - along <= tol ? b : f;
                }
            }
        return best;
    };
    std::vector<Piece> out;
    for (const auto& c : contacts) {
        const double dx = c[1].x - c[0].x, dy = c[1].y - c[0].y, len = std::hypot(dx, dy);
        if (len <= tol) continue;
        std::vector<double> ts{0, 1};
        for (const Ring2& r : rings)
            for (size_t i = 0; i < r.size(); ++i) {
                const Vec2 &a = r[i], &b = r[(i + 1) % r.size()];
                const double ex = b.x - a.x, ey = b.y - a.y;
                const double den = cross2(dx, dy, ex, ey);
                if (std::fabs(den) <= 1e-12 * len * std::hypot(ex, ey)) continue;  // parallel
                const double t = cross2(a.x - c[0].x, a.y - c[0].y, ex, ey) / den;
                const double u = cross2(a.x - c[0].x, a.y - c[0].y, dx, dy) / den;
                if (t > 0 && t < 1 && u >= 0 && u <= 1) ts.push_back(t);
            }
        std::sort(ts.begin(), ts.end());
        for (size_t k = 0; k + 1 < ts.size(); ++k) {
            if ((ts[k + 1] - ts[k]) * len <= tol) continue;
            const double tm = 0.5 * (ts[k] + ts[k + 1]);
            const Vec2 mid{c[0].x + tm * dx, c[0].y + tm * dy};
            if (!inside_rings(rings, mid) || distance_to_rings(rings, mid) <= tol) continue;
            Piece pc;
            for (int e = 0; e < 2; ++e) {
                const double t = ts[k + size_t(e)];
                pc.p[e] = {c[0].x + t * dx, c[0].y + t * dy};
                Vec2 q;
                pc.on[e] = onto_boundary(pc.p[e], q) <= tol;
                if (pc.on[e]) pc.p[e] = q;
            }
            if (pc.length() > tol) out.push_back(pc);
        }
    }
    return out;
}

// Contact pieces that make patch edges worth having: ends within `weld` of
// each other (or of a ring vertex) become one, pieces are split where others
// end on them or cross them, pieces shorter than 8 `weld` go (far below a
// patch, they would only leave slivers), and the rest are taken longest
// first, each only if it keeps clear of the ring edges and of the pieces
// taken: further than `weld` from them except at a shared end, meeting them
// there at 10° or more (or going on in line), and crossing none of them; an
// end on the boundary meets its ring edge at 10° or more.
// Ends within `weld` of each other or of a ring vertex become one point; the
// points so far (ring vertices and piece ends), for welding more to.
std::vector<Vec2> weld_ends(const std::vector<Ring2>& rings, std::vector<Piece>& pieces,
                            double weld) {
    std::vector<Vec2> reps;
    for (const Ring2& r : rings) reps.insert(reps.end(), r.begin(), r.end());
    for (Piece& pc : pieces)
        for (Vec2& p : pc.p) {
            bool found = false;
            for (size_t k = 0; k < reps.size() && !found; ++k)
                if (std::hypot(p.x - reps[k].x, p.y - reps[k].y) <= weld) {
                    p = reps[k];
                    found = true;
                }
            if (!found) reps.push_back(p);
        }
    return reps;
}

// Where an end of one piece lies on another (a wall's foot meeting the
// foot of the wall it abuts), or two pieces cross, the other piece is split
// there, at exactly that point: the pieces then meet at a shared end and the
// triangulation never has to construct an intersection. Crossings are welded
// to `reps` too.
void split_where_pieces_meet(std::vector<Piece>& pieces, std::vector<Vec2>& reps, double weld) {
    auto cross_point = [](const Piece& a, const Piece& b, Vec2& x) {
        const double ux = a.p[1].x - a.p[0].x, uy = a.p[1].y - a.p[0].y, vx = b.p[1].x - b.p[0].x,
                     vy = b.p[1].y - b.p[0].y;
        const double den = ux * vy - uy * vx;
        if (den == 0) return false;
        const double wx = b.p[0].x - a.p[0].x, wy = b.p[0].y - a.p[0].y;
        const double t = (wx * vy - wy * vx) / den, u = (wx * uy - wy * ux) / den;
        if (!(t > 0 && t < 1 && u > 0 && u < 1)) return false;
        x = {a.p[0].x + t * ux, a.p[0].y + t * uy};
        return true;
    };
    auto is_end = [](const Piece& q, const Vec2& e) {
        return (q.p[0].x == e.x && q.p[0].y == e.y) || (q.p[1].x == e.x && q.p[1].y == e.y);
    };
    for (int pass = 0; pass < 4; ++pass) {
        bool changed = false;
        std::vector<Piece> next;
        for (size_t i = 0; i < pieces.size(); ++i) {
            // Points where piece i is to be split: ends of other pieces on it, crossings.
            std::vector<Vec2> at;
            const Piece& q = pieces[i];
            for (size_t j = 0; j < pieces.size(); ++j) {
                if (j == i) continue;
                for (const Vec2& e : pieces[j].p)
                    if (!is_end(q, e) && point_segment_distance(e, q.p[0], q.p[1]) <= weld &&
                        std::hypot(e.x - q.p[0].x, e.y - q.p[0].y) > weld &&
                        std::hypot(e.x - q.p[1].x, e.y - q.p[1].y) > weld)
                        at.push_back(e);
                Vec2 x;
                if (cross_point(q, pieces[j], x)) {
                    bool known = false;
                    for (const Vec2& r : reps)
                        if (std::hypot(x.x - r.x, x.y - r.y) <= weld) {
                            x = r;
                            known = true;
                            break;
                        }
                    if (!known) reps.push_back(x);
                    if (!is_end(q, x)) at.push_back(x);
                }
            }
            if (at.empty()) {
                next.push_back(q);
                continue;
            }
            changed = true;
            const double ux = q.p[1].x - q.p[0].x, uy = q.p[1].y - q.p[0].y;
            std::sort(at.begin(), at.end(), [&](const Vec2& a, const Vec2& b) {
                return (a.x - q.p[0].x) * ux + (a.y - q.p[0].y) * uy <
                       (b.x - q.p[0].x) * ux + (b.y - q.p[0].y) * uy;
            });
            Piece cur{{q.p[0], q.p[0]}, {q.on[0], false}};
            for (const Vec2& x : at) {
                if (x.x == cur.p[0].x && x.y == cur.p[0].y) continue;
                cur.p[1] = x;
                next.push_back(cur);
                cur = Piece{{x, x}, {false, false}};
            }
            cur.p[1] = q.p[1];
            cur.on[1] = q.on[1];
            next.push_back(cur);
        }
        pieces.swap(next);
        if (!changed) break;
    }
}

// Pieces longer than 8 `weld`, longest first, each taken only if it keeps
// clear of the ring edges and of the pieces taken (see tidy_contacts).
std::vector<Piece> take_clear_pieces(const std::vector<Ring2>& rings,
                                     const std::vector<Piece>& pieces, double weld) {
    std::vector<Piece> sorted;
    for (const Piece& pc : pieces)
        if (pc.length() > 8 * weld) sorted.push_back(pc);
    std::sort(sorted.begin(), sorted.end(),
              [](const Piece& a, const Piece& b) { return a.length() > b.length(); });
    const double kSin = std::sin(10 * M_PI / 180);
    auto same = [](const Vec2& a, const Vec2& b) { return a.x == b.x && a.y == b.y; };
    auto sine = [](const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
        const double ux = b.x - a.x, uy = b.y - a.y, vx = d.x - c.x, vy = d.y - c.y;
        return std::fabs(ux * vy - uy * vx) / (std::hypot(ux, uy) * std::hypot(vx, vy));
    };
    auto orient = [](const Vec2& o, const Vec2& p, const Vec2& q) {
        return (p.x - o.x) * (q.y - o.y) - (p.y - o.y) * (q.x - o.x);
    };
    auto crosses = [&](const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
        const double d1 = orient(a, b, c), d2 = orient(a, b, d), d3 = orient(c, d, a),
                     d4 = orient(c, d, b);
        return ((d1 < 0 && d2 > 0) || (d1 > 0 && d2 < 0)) &&
               ((d3 < 0 && d4 > 0) || (d3 > 0 && d4 < 0));
    };
    // Distance between segments (a, b) and (c, d), leaving out ends they share.
    auto apart = [&](const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
        double m = HUGE_VAL;
        if (!same(a, c) && !same(a, d)) m = std::min(m, point_segment_distance(a, c, d));
        if (!same(b, c) && !same(b, d)) m = std::min(m, point_segment_distance(b, c, d));
        if (!same(c, a) && !same(c, b)) m = std::min(m, point_segment_distance(c, a, b));
        if (!same(d, a) && !same(d, b)) m = std::min(m, point_segment_distance(d, a, b));
        return m;
    };
    std::vector<Piece> taken;
    for (const Piece& pc : sorted) {
        const Vec2 &a = pc.p[0], &b = pc.p[1];
        bool ok = true;
        for (const Ring2& r : rings)
            for (size_t i = 0; i < r.size() && ok; ++i) {
                const Vec2 &c = r[i], &d = r[(i + 1) % r.size()];
                double m = HUGE_VAL;  // clearance, leaving out the ends that lie on this edge
                bool ends_on = false;
                for (int e = 0; e < 2; ++e) {
                    const double de = point_segment_distance(pc.p[e], c, d);
                    if (pc.on[e] && de <= weld)
                        ends_on = true;
                    else
                        m = std::min(m, de);
                }
                // An end put on this edge may sit a rounding error beyond it: that is no crossing.
                if (!ends_on && crosses(a, b, c, d)) {
                    ok = false;
                    break;
                }
                if (!same(c, a) && !same(c, b)) m = std::min(m, point_segment_distance(c, a, b));
                if (!same(d, a) && !same(d, b)) m = std::min(m, point_segment_distance(d, a, b));
                ok = m > weld && (!ends_on || sine(a, b, c, d) >= kSin);
            }
        for (size_t k = 0; k < taken.size() && ok; ++k) {
            const Vec2 &c = taken[k].p[0], &d = taken[k].p[1];
            if (crosses(a, b, c, d))
                ok = false;  // left where splitting did not meet: the CDT would construct it
            else if (same(a, c) || same(a, d) || same(b, c) || same(b, d)) {
                if ((same(a, c) && same(b, d)) || (same(a, d) && same(b, c)))
                    ok = false;  // the same piece
                else if (sine(a, b, c, d) < kSin) {
                    // Continuing in line from a shared end is fine; folding back along the other is
                    // not.
                    const Vec2 s = (same(a, c) || same(a, d)) ? a : b;
                    const Vec2 pa = same(s, a) ? b : a, pcn = same(s, c) ? d : c;
                    ok = (pa.x - s.x) * (pcn.x - s.x) + (pa.y - s.y) * (pcn.y - s.y) < 0;
                }
                ok = ok && apart(a, b, c, d) > weld;
            } else
                ok = apart(a, b, c, d) > weld;
        }
        if (ok) taken.push_back(pc);
    }
    return taken;
}

std::vector<Piece> tidy_contacts(const std::vector<Ring2>& rings, std::vector<Piece> pieces,
                                 double weld) {
    std::vector<Vec2> reps = weld_ends(rings, pieces, weld);
    split_where_pieces_meet(pieces, reps, weld);
    return take_clear_pieces(rings, pieces, weld);
}

// Puts point p, which lies on the domain's boundary, into the refined
// triangulation: the vertex already there, or a new vertex splitting the
// constrained edge it lies on (told so explicitly: after rounding p may sit a
// hair off the edge, and a plain insertion would leave a sliver beside it).
// The edge is looked for around the face p falls in, within `weld`, and split
// only if both triangles on it stay counter-clockwise with p in it.
CDT::Vertex_handle insert_on_boundary(CDT& cdt, const Vec2& p, double weld) {
    const K::Point_2 P(p.x, p.y);
    CDT::Locate_type lt;
    int li;
    CDT::Face_handle f = cdt.locate(P, lt, li);
    if (lt == CDT::VERTEX) return f->vertex(li);
    if (lt == CDT::EDGE) return cdt.insert(P, lt, f, li);
    CDT::Vertex_handle best_v;
    double best_vd = HUGE_VAL, best_ed = HUGE_VAL;
    CDT::Face_handle best_f;
    int best_i = -1;
    auto consider = [&](CDT::Face_handle g) {
        for (int k = 0; k < 3; ++k) {
            CDT::Vertex_handle v = g->vertex(k);
            if (cdt.is_infinite(v)) continue;
            const double dv = std::hypot(v->point().x() - p.x, v->point().y() - p.y);
            if (dv < best_vd) {
                best_vd = dv;
                best_v = v;
            }
            CDT::Vertex_handle a = g->vertex(g->cw(k)), b = g->vertex(g->ccw(k));
            if (cdt.is_infinite(a) || cdt.is_infinite(b) || !cdt.is_constrained(CDT::Edge(g, k)))
                continue;
            const double de = point_segment_distance(p, {a->point().x(), a->point().y()},
                                                     {b->point().x(), b->point().y()});
            if (de < best_ed) {
                best_ed = de;
                best_f = g;
                best_i = k;
            }
        }
    };
    for (int k = 0; k < 3; ++k) {  // the faces around the located face's vertices
        if (cdt.is_infinite(f->vertex(k))) continue;
        auto fc = cdt.incident_faces(f->vertex(k)), done = fc;
        do {
            if (!cdt.is_infinite(fc)) consider(fc);
        } while (++fc != done);
    }
    if (best_vd <= weld) return best_v;
    if (best_i >= 0 && best_ed <= weld) {
        bool valid = true;
        for (CDT::Face_handle g : {best_f, best_f->neighbor(best_i)}) {
            if (cdt.is_infinite(g)) continue;
            const int i = g == best_f ? best_i : g->index(best_f);
            // g is (c, b, a) counter-clockwise; split at P it becomes (c, b, P) and (c, P, a).
            const K::Point_2 &a = g->vertex(g->cw(i))->point(), &b = g->vertex(g->ccw(i))->point(),
                             &c = g->vertex(i)->point();
            valid = valid && CGAL::orientation(c, b, P) == CGAL::LEFT_TURN &&
                    CGAL::orientation(c, P, a) == CGAL::LEFT_TURN;
        }
        if (valid) return cdt.insert(P, CDT::EDGE, best_f, best_i);
    }
    return cdt.insert(P, lt, f, li);
}

// The union's rings as the triangulation gets them: simplified without
// crossing one another (see simplify and rings_cross: a hole whose points on
// the outer ring that ring's simplification drops pokes out through the
// chord). Rings thinner than `tol` (4 area / perimeter: zero-width seams
// between coplanar faces) go: holes are filled, outer slivers are left out
// and counted in dropped_area. Adjusts union_area to the rings kept, as
// triangulated: the simplification moves a boundary by up to `tol`, which
// changes the area by up to its perimeter x tol (a 2e-5 m notch in a 1 m edge
// is 1e-5 m²), and the mesh's area must agree with the region's.
std::vector<Ring2> clean_rings(const std::vector<Ring2>& raw, double tol, RegionTriangles& out) {
    std::vector<std::pair<size_t, Vec2>> all;
    for (size_t k = 0; k < raw.size(); ++k)
        for (const Vec2& v : raw[k]) all.push_back({k, v});
    std::sort(all.begin(), all.end(),
              [](const auto& p, const auto& q) { return p.second.x < q.second.x; });
    std::vector<Ring2> kept;
    for (size_t k = 0; k < raw.size(); ++k) {
        const Ring2& r = raw[k];
        const double a = ring_area(r);
        if (4 * std::fabs(a) < tol * ring_perimeter(r)) {
            out.union_area -= a;  // outer rings counter-clockwise (a > 0), holes clockwise
            if (a > 0) out.dropped_area += a;
            continue;
        }
        Ring2 s = simplify(r, tol, k, all);
        if (s.size() < 3) {
            out.union_area -= a;
            if (a > 0) out.dropped_area += a;
            continue;
        }
        out.union_area += ring_area(s) - a;  // both signed alike
        kept.push_back(std::move(s));
    }
    return kept;
}

// The rings of `set`'s polygons with holes; adds up their area.
void append_rings(const EPolygonSet& set, std::vector<Ring2>& rings, double& area) {
    std::vector<EPwh> pwh;
    set.polygons_with_holes(std::back_inserter(pwh));
    for (const EPwh& p : pwh) {
        if (p.is_unbounded()) continue;
        Ring2 outer = to_ring(p.outer_boundary());
        area += std::fabs(ring_area(outer));
        rings.push_back(std::move(outer));
        for (auto h = p.holes_begin(); h != p.holes_end(); ++h) {
            Ring2 hole = to_ring(*h);
            area -= std::fabs(ring_area(hole));
            rings.push_back(std::move(hole));
        }
    }
}

// Whether two edges of the rings, as the CDT gets them, cross (exact
// predicates on the doubles). CGAL's CDT then constructs the crossing point
// inexactly, a rounding error off both edges, and Delaunay refinement, which
// splits edges at rounded midpoints, can put a point beyond the sliver that
// leaves and break the conflict zone it re-triangulates (CGAL's check
// "n == zone.fh" in Mesh_2/Refine_edges.h in a debug build, SIGSEGV in
// star_hole in a release build). Touching (a vertex on an edge, collinear
// overlaps) is exact and safe. Edges are swept in order of their smallest x.
bool rings_cross(const std::vector<Ring2>& rings) {
    struct Edge {
        K::Point_2 a, b;
        double x0, x1, y0, y1;
    };
    std::vector<Edge> edges;
    for (const Ring2& r : rings)
        for (size_t i = 0; i < r.size(); ++i) {
            const Vec2 &a = r[i], &b = r[(i + 1) % r.size()];
            edges.push_back({K::Point_2(a.x, a.y), K::Point_2(b.x, b.y), std::min(a.x, b.x),
                             std::max(a.x, b.x), std::min(a.y, b.y), std::max(a.y, b.y)});
        }
    std::sort(edges.begin(), edges.end(), [](const Edge& e, const Edge& f) { return e.x0 < f.x0; });
    for (size_t i = 0; i < edges.size(); ++i)
        for (size_t j = i + 1; j < edges.size() && edges[j].x0 <= edges[i].x1; ++j) {
            const Edge &e = edges[i], &f = edges[j];
            if (f.y0 > e.y1 || e.y0 > f.y1) continue;
            if (CGAL::orientation(e.a, e.b, f.a) * CGAL::orientation(e.a, e.b, f.b) < 0 &&
                CGAL::orientation(f.a, f.b, e.a) * CGAL::orientation(f.a, f.b, e.b) < 0)
                return true;
        }
    return false;
}

// Stage 1: the exact union of the region's polygons less the covered part, as
// simplified rings of three or more points. Sets union_area and covered_area.
std::vector<Ring2> union_rings(const std::vector<EPolygon>& simple,
                               const std::vector<EPolygon>& cover, double simplify_tol,
                               RegionTriangles& out) {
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
        append_rings(set, rings, out.union_area);
        if (!cover.empty()) out.covered_area = std::max(0.0, out.covered_area - out.union_area);
    } catch (const CGAL::Failure_exception& e) {
        // CGAL refused the union (a failed check): join the polygons one at a
        // time, leaving out those it refuses (their area is reported) and the
        // cover (then counted twice).
        rings.clear();
        out.union_area = 0;
        out.covered_area = 0;
        EPolygonSet set;
        size_t left_out = 0;
        for (const EPolygon& p : simple) try {
                EPolygonSet trial = set;
                trial.join(p);
                set = std::move(trial);
            } catch (const CGAL::Failure_exception&) {
                ++left_out;
                out.dropped_area += std::fabs(CGAL::to_double(p.area()));
            }
        append_rings(set, rings, out.union_area);
        out.failure = "CGAL refused the union (" + std::string(e.what()) +
                      "); joined one by one, " + std::to_string(left_out) + " of " +
                      std::to_string(simple.size()) + " polygons left out";
    }
    return clean_rings(rings, simplify_tol, out);
}

// Four points of a box well around the rings (see triangulate).
std::array<K::Point_2, 4> padding_box(const std::vector<Ring2>& rings, double max_edge) {
    double lox = HUGE_VAL, loy = HUGE_VAL, hix = -HUGE_VAL, hiy = -HUGE_VAL;
    for (const Ring2& r : rings)
        for (const Vec2& v : r) {
            lox = std::min(lox, v.x);
            loy = std::min(loy, v.y);
            hix = std::max(hix, v.x);
            hiy = std::max(hiy, v.y);
        }
    const double pad = std::hypot(hix - lox, hiy - loy) + max_edge;
    return {K::Point_2(lox - pad, loy - pad), K::Point_2(hix + pad, loy - pad),
            K::Point_2(hix + pad, hiy + pad), K::Point_2(lox - pad, hiy + pad)};
}

// Below this angle (radians) at a ring vertex, no Delaunay refinement.
constexpr double kSharpestRefinable = 1e-4;

// The smallest angle between the two edges at any vertex of the rings, in
// radians (a spike or a crack; pi where a vertex is flat).
double smallest_angle(const std::vector<Ring2>& rings) {
    double smallest = M_PI;
    for (const Ring2& r : rings)
        for (size_t i = 0; i < r.size() && r.size() >= 3; ++i) {
            const Vec2& v = r[i];
            const Vec2& a = r[(i + r.size() - 1) % r.size()];
            const Vec2& b = r[(i + 1) % r.size()];
            const double ax = a.x - v.x, ay = a.y - v.y, bx = b.x - v.x, by = b.y - v.y;
            smallest =
                std::min(smallest, std::atan2(std::fabs(ax * by - ay * bx), ax * bx + ay * by));
        }
    return smallest;
}

// The constrained Delaunay triangulation of the rings (and the box's corners), domain marked.
void build_cdt(CDT& cdt, const std::vector<Ring2>& rings, const std::array<K::Point_2, 4>* box) {
    cdt.clear();
    for (const Ring2& r : rings) {
        if (r.size() < 3) continue;
        std::vector<K::Point_2> pts;
        for (const Vec2& v : r) pts.emplace_back(v.x, v.y);
        cdt.insert_constraint(pts.begin(), pts.end(), true);
    }
    if (box)
        for (const K::Point_2& corner : *box) cdt.insert(corner);
    mark_domain(cdt);
}

// Delaunay refinement to the patch criteria; false if it exceeds `budget`
// vertices or CGAL fails (then `failure` says so).
bool refine_cdt(CDT& cdt, double bound, double max_area, size_t budget, std::string& failure) {
    try {
        Mesher mesher(cdt, Criteria(bound, max_area));
        mesher.init(true);
        // A step inserts at most one vertex; CGAL can also step without
        // end and without inserting (an encroached subsegment it cannot
        // split): both budgets.
        for (size_t steps = 0; !mesher.is_refinement_done(); ++steps) {
            mesher.step_by_step_refine_mesh();
            if (cdt.number_of_vertices() > budget || steps > 4 * budget) return false;
        }
        return true;
    } catch (const CGAL::Failure_exception& e) {
        failure = "CGAL failed in the refinement (" + std::string(e.what()) + "); refined less";
        return false;
    }
}

// Stage 2: the rings' CDT, refined. Small input angles can make the
// angle-bounded refinement cascade; when it exceeds the budget, refine by size
// only, and failing that keep the CDT. With `box` (when there are contacts),
// its four corners keep every ring edge off the convex hull, so that a
// contact's end a rounding error outside the boundary still falls in a face,
// and splitting a boundary edge there cannot make the hull reflex. They lie
// outside the domain (never exported) and, constrained edges between, change
// nothing inside.
void triangulate(CDT& cdt, const std::vector<Ring2>& rings, const std::array<K::Point_2, 4>* box,
                 double max_area, double angle_bound, size_t budget, RegionTriangles& out) {
    build_cdt(cdt, rings, box);
    if (!refine_cdt(cdt, angle_bound, max_area, budget, out.failure)) {
        out.angle_bounded = false;
        build_cdt(cdt, rings, box);
        if (!refine_cdt(cdt, 0.0, max_area, budget, out.failure)) {
            out.refined = false;
            build_cdt(cdt, rings, box);
        }
    }
    mark_domain(cdt);
}

// Stage 3: contact edges go into the refined triangulation, not before its
// refinement: Delaunay refinement splits every constrained subsegment a
// vertex encroaches, and contacts that cross thin regions or end near other
// features made CGAL's refiner step without end or construct non-finite
// points (FZK-Haus stair stringers). Inserting a constraint only
// re-triangulates the faces it crosses, from the vertices around it; pieces
// are split to half a patch edge first so that those faces stay patch-sized,
// and faces still larger than a patch are split at their centroids (a point
// insertion keeps the triangulation conforming). Returns the number of
// contacts that became edges; CGAL's exceptions pass through.
size_t insert_contacts(CDT& cdt, const std::vector<Piece>& inner, const std::vector<Ring2>& rings,
                       double max_area, double weld, size_t budget) {
    const double max_edge = std::sqrt(4 * max_area / std::sqrt(3.0));
    size_t edges = 0;
    for (const Piece& c : inner) {
        // Refinement vertices a hair from the line would leave slivers
        // along it: those closer than a fifth of a patch edge make way
        // (the line's own points, a half edge apart, take their place).
        std::vector<CDT::Vertex_handle> in_the_way;
        for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v)
            if (point_segment_distance({v->point().x(), v->point().y()}, c.p[0], c.p[1]) <
                    0.2 * max_edge &&
                !cdt.are_there_incident_constraints(v))
                in_the_way.push_back(v);
        for (CDT::Vertex_handle v : in_the_way) cdt.remove(v);
        CDT::Vertex_handle ends[2];
        for (int e = 0; e < 2; ++e)
            ends[e] = c.on[e] ? insert_on_boundary(cdt, c.p[e], weld)
                              : cdt.insert(K::Point_2(c.p[e].x, c.p[e].y));
        if (ends[0] == ends[1]) continue;
        ++edges;
        const K::Point_2 p0 = ends[0]->point(), p1 = ends[1]->point();
        const int parts = std::max(1, int(std::ceil(c.length() / (0.5 * max_edge))));
        CDT::Vertex_handle prev = ends[0];
        for (int k = 1; k <= parts; ++k) {
            const double t = double(k) / parts;
            CDT::Vertex_handle next = k == parts
                                          ? ends[1]
                                          : cdt.insert(K::Point_2(p0.x() + t * (p1.x() - p0.x()),
                                                                  p0.y() + t * (p1.y() - p0.y())));
            if (next != prev) cdt.insert_constraint(prev, next);
            prev = next;
        }
    }
    mark_by_rings(cdt, rings);
    for (size_t inserted = 0; inserted < budget;) {
        std::vector<K::Point_2> centres;
        for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
            if (f->is_in_domain() &&
                std::fabs(CGAL::to_double(CGAL::area(f->vertex(0)->point(), f->vertex(1)->point(),
                                                     f->vertex(2)->point()))) > max_area)
                centres.push_back(CGAL::centroid(f->vertex(0)->point(), f->vertex(1)->point(),
                                                 f->vertex(2)->point()));
        if (centres.empty()) break;
        for (const auto& p : centres) cdt.insert(p);
        inserted += centres.size();
        mark_by_rings(cdt, rings);
    }
    return edges;
}

// Stage 4: the domain's triangles, counter-clockwise, on shared points.
void export_domain(const CDT& cdt, RegionTriangles& out) {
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
}

// The polygons as they are, each a fan of triangles: where CGAL failed
// outside the stages' own fallbacks. Overlaps are counted twice.
RegionTriangles fan_triangles(const std::vector<Ring2>& polygons) {
    RegionTriangles rt;
    rt.refined = false;
    for (const Ring2& ring : polygons)
        for (size_t k = 1; k + 1 < ring.size(); ++k) {
            int base = int(rt.points.size());
            rt.points.insert(rt.points.end(), {ring[0], ring[k], ring[k + 1]});
            double a = 0.5 * ((ring[k].x - ring[0].x) * (ring[k + 1].y - ring[0].y) -
                              (ring[k + 1].x - ring[0].x) * (ring[k].y - ring[0].y));
            if (a > 0)
                rt.tri.insert(rt.tri.end(), {base, base + 1, base + 2});
            else if (a < 0)
                rt.tri.insert(rt.tri.end(), {base, base + 2, base + 1});
            rt.union_area += std::fabs(a);
        }
    return rt;
}

RegionTriangles mesh_region_stages(const std::vector<Ring2>& polygons, double max_area,
                                   double angle_bound, double simplify_tol,
                                   const std::vector<std::array<Vec2, 2>>& contacts,
                                   const std::vector<Ring2>& covered) {
    const double max_edge = std::sqrt(4 * max_area / std::sqrt(3.0));
    RegionTriangles out;
    // Non-simple rings are split into fan triangles first.
    std::vector<EPolygon> simple = simple_polygons(polygons), cover = simple_polygons(covered);
    if (simple.empty()) return out;
    const std::vector<Ring2> rings = union_rings(simple, cover, simplify_tol, out);
    if (rings.empty()) return out;  // covered entirely, or nothing left after simplification
    // Contact edges: their stretches inside the domain, ending on its boundary where they reach it.
    const double weld = std::max(simplify_tol, 1e-3 * max_edge);
    const std::vector<Piece> inner =
        tidy_contacts(rings, clip_contacts(rings, contacts, weld), weld);
    out.boundary = rings;
    size_t boundary_vertices = 0;
    for (const Ring2& r : rings) boundary_vertices += r.size();
    const double expected = out.union_area / (0.25 * max_edge * max_edge) + 1;
    const size_t budget = size_t(8 * expected) + 4 * boundary_vertices + 64;
    const std::array<K::Point_2, 4> box = padding_box(rings, max_edge);
    CDT cdt;
    // Rounded to doubles, the union's rings cross (clean_rings should leave
    // none), or a vertex of theirs is a spike or a crack too sharp for
    // Delaunay refinement (a fuzzed Duplex fragment had one of 1e-12 rad, and
    // CGAL's refiner never returned from one step; real exports' sharpest are
    // near 1 degree): the CDT alone, no refinement or contact edges (the
    // mesher bisects its triangles to the patch area).
    const bool cross = rings_cross(rings);
    const double sharpest = cross ? M_PI : smallest_angle(rings);
    if (cross || sharpest < kSharpestRefinable) {
        build_cdt(cdt, rings, nullptr);
        out.refined = false;
        char angle[96];
        std::snprintf(angle, sizeof angle, "its boundary has an angle of %.2g degrees",
                      sharpest * 180 / M_PI);
        out.failure = std::string(cross ? "its boundary rings cross after rounding" : angle) +
                      "; triangulated without refinement or contact edges";
        export_domain(cdt, out);
        return out;
    }
    triangulate(cdt, rings, inner.empty() ? nullptr : &box, max_area, angle_bound, budget, out);
    out.contact_edges = 0;
    if (!inner.empty()) try {
            out.contact_edges = insert_contacts(cdt, inner, out.boundary, max_area, weld, budget);
        } catch (const CGAL::Failure_exception& e) {
            // CGAL refused a contact (a failed check): the region without them.
            out.failure = "CGAL refused a contact edge (" + std::string(e.what()) +
                          "); meshed without contact edges";
            out.contact_edges = 0;
            triangulate(cdt, rings, nullptr, max_area, angle_bound, budget, out);
        }
    export_domain(cdt, out);
    return out;
}

}  // namespace

RegionTriangles mesh_region(const std::vector<Ring2>& polygons, double max_area, double angle_bound,
                            double simplify_tol, const std::vector<std::array<Vec2, 2>>& contacts,
                            const std::vector<Ring2>& covered) {
    try {
        return mesh_region_stages(polygons, max_area, angle_bound, simplify_tol, contacts, covered);
    } catch (const CGAL::Failure_exception& e) {
        RegionTriangles rt = fan_triangles(polygons);
        rt.failure = "CGAL failed (" + std::string(e.what()) +
                     "); the polygons fan-triangulated as they are";
        return rt;
    }
}

}  // namespace radsim
