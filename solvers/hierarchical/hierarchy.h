// The element hierarchy of hierarchical radiosity (Hanrahan, Salzman &
// Aupperle 1991) with clusters above it (Smits, Arvo & Greenberg 1994;
// Sillion 1995): one flat array of nodes.
//   - Surface nodes are triangles. The input elements (the roots) are the
//     patches of a coarse mesh of the scene; each is split on demand into
//     four by its edge midpoints, which keeps the shape (every child is
//     similar to its parent), so refinement never makes slivers.
//   - Cluster nodes group input elements by a median-split volume hierarchy.
//     A cluster sends light as the sum of its elements, using its projected
//     area towards the receiver (a table over directions, below) and its
//     area-weighted mean radiosity.
// Links (what a node gathers from) live on the receiving surface node;
// clusters only send (gathering into surfaces keeps each receiver's own
// normal; the linking still costs O(n log n): every input element links to
// the O(log n) clusters that are far enough).
#pragma once
#include <cstdint>
#include <vector>

#include "core/box_tree.h"
#include "core/patches.h"
#include "core/vec.h"

namespace radsim {

constexpr uint32_t kNoNode = 0xffffffffu;

// Gathered irradiance at the receiver per unit radiosity of the source,
// H_recv += F B_src, and a bound on the estimate's error.
struct Link {
    uint32_t src = kNoNode;
    float F = 0;  // the receiver's mean form factor to the source, visibility included
    // What the oracle decides by: the factor again, from visibility rays of
    // their own (so that which links are kept does not depend on F and the
    // kept ones are not biased low), its error bound, and the part of that
    // bound that splitting the receiver removes.
    float F_decide = 0;
    float err = 0;
    float err_receiver = 0;
    // 1: the visibility rays disagreed (a shadow boundary crosses the pair);
    // 2: a lamp's rays agreed but no shaft proves the pair unoccluded.
    uint8_t partial = 0;
    uint8_t checked = 0;  // the refinement oracle accepted it with the current radiosities
};

struct HNode {
    uint32_t parent = kNoNode;
    uint32_t child = kNoNode;  // first child; the children are consecutive
    uint8_t children = 0;      // 4 for a split surface, 2..4 for a cluster, 0 for a leaf
    uint8_t level = 0;         // 0 for an input element
    bool cluster = false;
    int root = -1;            // surface: the input element (patch of the coarse mesh) it lies in
    uint32_t twin = kNoNode;  // surface: the back side's node of a two-sided triangle
    // Surface: its triangle. Cluster: the input elements [first, last) in
    // Hierarchy::order and the table of its projected area.
    Vec3 v[3];
    uint32_t first = 0, last = 0;
    Vec3 centre;        // surface: centroid; cluster: area-weighted centroid of its elements
    double area = 0;    // one-sided surface area
    double radius = 0;  // of the bounding sphere about centre
    Box3 box;
    std::vector<Link> links;
};

class Hierarchy {
  public:
    // Input elements are the patches of `coarse` (one node each, ids 0..n-1),
    // clusters follow them (the root cluster is `top()`).
    explicit Hierarchy(const PatchMesh& coarse);

    const PatchMesh& coarse() const { return coarse_; }
    std::vector<HNode> nodes;
    uint32_t top() const { return top_; }
    size_t input_elements() const { return coarse_.size(); }
    size_t clusters() const { return clusters_; }

    // Normal, reflectance, exitance, region of a surface node: its input element's.
    const Vec3& normal(uint32_t n) const { return coarse_.normal[size_t(nodes[n].root)]; }
    const Rgb& reflectance(uint32_t n) const { return coarse_.reflectance[size_t(nodes[n].root)]; }
    const Rgb& exitance(uint32_t n) const { return coarse_.exitance[size_t(nodes[n].root)]; }
    int region(uint32_t n) const { return coarse_.region[size_t(nodes[n].root)]; }
    // The closed room (solvers/geometry/closed_rooms.h) node n lies in: a
    // surface's input element's, a cluster's when all its elements share it;
    // -1 for none. set_rooms gives the input elements' (before any split).
    void set_rooms(const std::vector<int>& element_room);
    int room(uint32_t n) const {
        if (element_room_.empty()) return -1;
        return nodes[n].cluster ? cluster_room_[n] : element_room_[size_t(nodes[n].root)];
    }

    // Splits surface node n into four by its edge midpoints (and its twin the
    // same way, so both sides keep one geometry). No-op when already split.
    void split(uint32_t n);
    // Whether cluster c holds input element e.
    bool holds(uint32_t c, int e) const {
        const HNode& k = nodes[c];
        return position_[size_t(e)] >= k.first && position_[size_t(e)] < k.last;
    }
    // Projected area of node n seen from direction d (unit, from n towards
    // the viewer): sum over its elements of A max(0, n_e·d). Exact for a
    // surface; for a cluster from a table of 16 x 16 octahedral directions.
    double projected_area(uint32_t n, const Vec3& d) const;
    // A point on node n for the sample (u0, u1, u2) in [0,1)³ and the input
    // element it lies on: a surface's own triangle, or an element of a
    // cluster chosen in proportion to area.
    Vec3 sample(uint32_t n, double u0, double u1, double u2, int* element) const;

    // Input elements in cluster order: cluster c holds order[first..last).
    std::vector<int> order;

  private:
    void build_clusters();
    const PatchMesh& coarse_;
    uint32_t top_ = kNoNode;
    size_t clusters_ = 0;
    std::vector<uint32_t> position_;  // of each input element in `order`
    std::vector<double> order_cdf_;   // prefix sums of area over `order`
    std::vector<float> table_;        // 256 projected areas per cluster
    std::vector<uint32_t> table_of_;  // node -> first entry in table_ (clusters)
    std::vector<int> element_room_, cluster_room_;
};

}  // namespace radsim
