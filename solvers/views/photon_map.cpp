#include "solvers/views/photon_map.h"

#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>

#include <algorithm>
#include <boost/iterator/counting_iterator.hpp>
#include <cmath>

#include "core/photometry.h"

namespace radsim {

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using PointMap = CGAL::Pointer_property_map<Point>::type;
using Traits = CGAL::Search_traits_adapter<size_t, PointMap, CGAL::Search_traits_3<Kernel>>;
using Search = CGAL::Orthogonal_k_neighbor_search<Traits>;
using Distance = Search::Distance;

}  // namespace

struct PhotonMap::Tree {
    std::vector<Point> points;
    Search::Tree tree;
    explicit Tree(const std::vector<Photon>& photons)
        : points(make_points(photons)),
          tree(boost::counting_iterator<size_t>(0), boost::counting_iterator<size_t>(points.size()),
               Search::Tree::Splitter(), Traits(CGAL::make_property_map(points))) {
        tree.build();  // now, not lazily at the first (concurrent) query
    }
    static std::vector<Point> make_points(const std::vector<Photon>& photons) {
        std::vector<Point> p;
        p.reserve(photons.size());
        for (const Photon& ph : photons) p.emplace_back(ph.p.x, ph.p.y, ph.p.z);
        return p;
    }
};

PhotonMap::PhotonMap(std::vector<Photon> photons, int k)
    : photons_(std::move(photons)), k_(std::max(k, 1)) {
    if (!photons_.empty()) tree_ = std::make_unique<Tree>(photons_);
}

PhotonMap::~PhotonMap() = default;

Rgb PhotonMap::irradiance(const Vec3& x, const Vec3& n) const {
    if (!tree_) return Rgb(0.0);
    constexpr double kSameFacing = 0.906;  // cos 25 degrees
    const Distance dist(CGAL::make_property_map(tree_->points));
    const Search search(tree_->tree, Point(x.x, x.y, x.z), unsigned(k_), 0, true, dist);
    // The k-th photon sets the radius and lies on the disc's edge: counting
    // it too would read k / (k - 1) too high where the density is even
    // (r_k² of a Poisson field is Gamma-distributed: E[k / (pi r_k²)] =
    // density k / (k - 1)); the photons inside are counted.
    Rgb sum(0.0), last(0.0);
    double r2 = 0;
    for (auto it = search.begin(); it != search.end(); ++it) {
        const Photon& ph = photons_[it->first];
        const Rgb power = dot(ph.n, n) >= kSameFacing ? ph.power : Rgb(0.0);
        sum += power;
        if (it->second >= r2) {
            r2 = it->second;
            last = power;
        }
    }
    return r2 > 0 ? (sum - last) / (kPi * r2) : Rgb(0.0);
}

}  // namespace radsim
