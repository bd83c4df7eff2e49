// A photon map (Jensen 1996, "Global illumination using photon maps";
// Jensen 2001, ch. 7): the photons that light paths leave on diffuse
// surfaces, in a kd-tree (CGAL's Orthogonal_k_neighbor_search; CGAL's
// headers stay in photon_map.cpp), and the density estimate of reflected
// radiance at a point from its k nearest photons,
//   L_r(x) = (rho / pi) sum_p Phi_p / (pi r²)            (Jensen 2001, Eq. 7.6)
// r the distance to the k-th nearest, which itself is left out of the sum
// (it lies on the disc's edge; with it the estimate reads k / (k - 1) high). Only photons on
// surfaces that face the same way (normals within 25 degrees) count, so that light does not leak
// through a thin wall or round a corner onto the other face. The estimate is
// consistent, not unbiased: its blur (r) and its noise both fall as the
// photons grow (the tests measure both).
#pragma once
#include <cstddef>
#include <memory>
#include <vector>

#include "core/vec.h"

namespace radsim {

struct Photon {
    Vec3 p;     // where it landed
    Vec3 n;     // the front normal of the surface there
    Rgb power;  // the flux it brings, W
};

class PhotonMap {
  public:
    PhotonMap(std::vector<Photon> photons, int k);
    ~PhotonMap();
    PhotonMap(const PhotonMap&) = delete;
    PhotonMap& operator=(const PhotonMap&) = delete;

    size_t size() const { return photons_.size(); }
    int k() const { return k_; }
    // Irradiance at x on a surface of normal n from the nearest photons,
    // W/m² (times rho / pi: the reflected radiance). Thread-safe.
    Rgb irradiance(const Vec3& x, const Vec3& n) const;

  private:
    struct Tree;
    std::vector<Photon> photons_;
    int k_;
    std::unique_ptr<Tree> tree_;
};

}  // namespace radsim
