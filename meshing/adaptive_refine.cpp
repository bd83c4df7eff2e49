#include "meshing/adaptive_refine.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "core/photometry.h"

namespace radsim {

namespace {

struct Traits : public OpenMesh::DefaultTraits {
    typedef OpenMesh::Vec3d Point;
    typedef OpenMesh::Vec3d Normal;
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

// Appends patch `src`'s attributes for a new triangle (a, b, c) of `out`.
void add_patch(PatchMesh& out, const PatchMesh& in, int src, uint32_t a, uint32_t b, uint32_t c,
               bool twin) {
    Vec3 pa = out.positions[a], pb = out.positions[b], pc = out.positions[c];
    double area = 0.5 * length(cross(pb - pa, pc - pa));
    out.tri.insert(out.tri.end(), {a, b, c});
    out.centroid.push_back((pa + pb + pc) / 3.0);
    out.normal.push_back(twin ? -in.normal[src] : in.normal[src]);
    out.area.push_back(area);
    out.reflectance.push_back(in.reflectance[in.twin[src] >= 0 && twin ? in.twin[src] : src]);
    out.exitance.push_back(in.exitance[in.twin[src] >= 0 && twin ? in.twin[src] : src]);
    // Glazing: a pane's transmittances are its material's, on both faces.
    if (in.glazed()) out.transmittance.push_back(in.transmittance[src]);
    if (in.diffusing()) out.diffuse_transmittance.push_back(in.diffuse_transmittance[src]);
    out.material.push_back(in.material[src]);
    out.region.push_back(in.region[src]);
    out.is_twin.push_back(uint8_t(twin));
    out.twin.push_back(-1);
}

// Pairs the last `count` patches (the backs) with the `count` before them (the fronts).
void link_twins(PatchMesh& out, size_t first_back) {
    size_t count = out.size() - first_back;
    for (size_t k = 0; k < count; ++k) {
        out.twin[first_back - count + k] = int(first_back + k);
        out.twin[first_back + k] = int(first_back - count + k);
    }
}

}  // namespace

PatchMesh refine_patches(const PatchMesh& in, const std::vector<Rgb>& B, const RefineOptions& opt,
                         RefineStats* stats) {
    RefineStats st;
    st.patches_before = in.size();
    double ymax = 0;
    for (const Rgb& b : B) ymax = std::max(ymax, luminance_y(b));
    const double floor = opt.dark_fraction * ymax;

    std::map<int, std::vector<int>> by_region;  // front patches only: twins follow their fronts
    for (size_t i = 0; i < in.size(); ++i)
        if (!in.is_twin[i]) by_region[in.region[i]].push_back(int(i));

    PatchMesh out;
    out.region_rings =
        in.region_rings;  // splitting patches leaves the regions' boundaries as they were
    for (auto& [region, patches] : by_region) {
        TriMesh tm;
        OpenMesh::FPropHandleT<int> origin;
        tm.add_property(origin);
        std::map<uint32_t, TriMesh::VertexHandle> vmap;
        bool manifold = true;
        for (int p : patches) {
            TriMesh::VertexHandle vh[3];
            for (int k = 0; k < 3; ++k) {
                uint32_t v = in.tri[3 * p + k];
                auto it = vmap.find(v);
                if (it == vmap.end()) {
                    const Vec3& q = in.positions[v];
                    it = vmap.emplace(v, tm.add_vertex(TriMesh::Point(q.x, q.y, q.z))).first;
                }
                vh[k] = it->second;
            }
            TriMesh::FaceHandle fh = tm.add_face(vh[0], vh[1], vh[2]);
            if (!fh.is_valid()) {
                manifold = false;
                break;
            }
            tm.property(origin, fh) = p;
        }
        if (manifold) {
            // Mark patches whose luminance differs from a neighbour's across an edge.
            std::set<TriMesh::EdgeHandle> split;
            for (TriMesh::FaceHandle f : tm.faces()) {
                int p = tm.property(origin, f);
                double yp = luminance_y(B[p]);
                bool marked = false;
                for (TriMesh::FaceHandle g : tm.ff_range(f)) {
                    double yg = luminance_y(B[tm.property(origin, g)]);
                    double scale = std::max({yp, yg, floor});
                    if (scale > 0 && std::fabs(yp - yg) > opt.threshold * scale &&
                        std::max(yp, yg) > floor)
                        marked = true;
                }
                if (!marked || in.area[p] <= opt.min_area) continue;
                ++st.marked;
                // Longest edge of the face.
                TriMesh::EdgeHandle best;
                double len = -1;
                for (TriMesh::HalfedgeHandle h : tm.fh_range(f)) {
                    double l = tm.calc_edge_length(h);
                    if (l > len) {
                        len = l;
                        best = tm.edge_handle(h);
                    }
                }
                split.insert(best);
            }
            for (TriMesh::EdgeHandle e : split) {
                TriMesh::HalfedgeHandle h = tm.halfedge_handle(e, 0);
                TriMesh::Point mid =
                    (tm.point(tm.from_vertex_handle(h)) + tm.point(tm.to_vertex_handle(h))) * 0.5;
                tm.split_copy(e, tm.add_vertex(mid));  // copies the face property to the new faces
                ++st.split_edges;
            }
        }
        // Flatten: this region's vertices once per side.
        bool two_sided = false;
        for (int p : patches) two_sided = two_sided || in.twin[p] >= 0;
        for (int side = 0; side < (two_sided ? 2 : 1); ++side) {
            uint32_t base = uint32_t(out.positions.size());
            if (manifold) {
                for (TriMesh::VertexHandle v : tm.vertices()) {
                    const TriMesh::Point& q = tm.point(v);
                    out.positions.push_back({q[0], q[1], q[2]});
                }
                size_t first = out.size();
                for (TriMesh::FaceHandle f : tm.faces()) {
                    uint32_t id[3], k = 0;
                    for (TriMesh::VertexHandle v : tm.fv_range(f))
                        id[k++] = base + uint32_t(v.idx());
                    int src = tm.property(origin, f);
                    if (side == 1) std::swap(id[1], id[2]);
                    add_patch(out, in, src, id[0], id[1], id[2], side == 1);
                }
                if (side == 1) link_twins(out, first);
            } else {  // not an OpenMesh-manifold region: copy it unchanged
                std::map<uint32_t, uint32_t> local;
                size_t first = out.size();
                for (int p : patches) {
                    uint32_t id[3];
                    for (int k = 0; k < 3; ++k) {
                        uint32_t v = in.tri[3 * p + k];
                        auto it = local.find(v);
                        if (it == local.end()) {
                            it = local.emplace(v, uint32_t(out.positions.size())).first;
                            out.positions.push_back(in.positions[v]);
                        }
                        id[k] = it->second;
                    }
                    if (side == 1) std::swap(id[1], id[2]);
                    add_patch(out, in, p, id[0], id[1], id[2], side == 1);
                }
                if (side == 1) link_twins(out, first);
            }
        }
    }
    for (size_t i = 0; i < out.size(); ++i)
        if (!out.is_twin[i]) out.geom_patch.push_back(uint32_t(i));
    out.build_vertex_adjacency();
    st.patches_after = out.size();
    if (stats) *stats = st;
    return out;
}

}  // namespace radsim
