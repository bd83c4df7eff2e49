// Photon mapping with a final gather (Jensen 1996; Jensen 2001, ch. 9,
// "the final gather"): photons from the emitting patches and the
// luminaires (emission_sampler.h) are traced through the scene and left on
// every diffuse surface they reach, in a global photon map (photon_map.h).
// A camera ray's first surface takes its direct light by next-event
// estimation (the emitters, with MIS against the gather ray, and the
// luminaires), and its indirect light by one cosine-weighted gather ray
// whose hit reads the map's radiance estimate (direct and indirect there):
// the map's blur is seen only after a diffuse bounce, where it does not
// show. Clear glass is crossed as render_path crosses it. Without specular
// materials in the scene there are no caustic paths, so no caustic map: a
// diffuse scene's light is all in the global map. Consistent: the photon
// count (RenderOptions::photons) trades the map's blur and noise for time.
// The sky is not a source (render refuses it for this method).
#pragma once
#include <memory>

#include "core/image.h"
#include "core/scene.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/views/path_tracer.h"

namespace radsim {

struct PhotonStats {
    size_t photons = 0;  // stored in the map
    size_t paths = 0;    // photon paths traced
    size_t rays = 0;
    double seconds = 0;  // tracing them and building the map
};

class PhotonMap;

// The map, traced once (opt.photons paths, opt.photon_lookup nearest,
// opt.seed), then any number of renders (passes) from it.
class PhotonMapper {
  public:
    PhotonMapper(const SceneGeometry& geo, const RenderOptions& opt);
    ~PhotonMapper();
    const PhotonStats& stats() const { return stats_; }
    // The photon-mapped radiance image, W/(m²·sr) per channel; `variance`
    // as render_path gives it (of the gather's samples: the map's own
    // error is shared by neighbouring pixels and not in it). opt's
    // luminaires must be the ones the map was traced with.
    Image render(const Camera& cam, const RenderOptions& opt, RenderStats* stats = nullptr,
                 Image* variance = nullptr) const;

  private:
    const SceneGeometry& geo_;
    std::unique_ptr<PhotonMap> map_;
    PhotonStats stats_;
};

// A map and one render from it; the map's tracing in stats (rays, seconds).
Image render_photon(const SceneGeometry& geo, const Camera& cam, const RenderOptions& opt,
                    RenderStats* stats = nullptr, Image* variance = nullptr);

}  // namespace radsim
