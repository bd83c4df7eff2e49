// What a camera sees before it renders (issues 16 and 20): a grid of primary
// rays through its image, classified as the front of a surface, the back of a
// one-sided surface, or nothing. A camera inside a solid or outside a closed
// building sees mostly backs; one under a ceiling wound the wrong way sees that
// ceiling's back (black in every method: one-sided surfaces absorb there);
// one aimed away from the model sees nothing. Each renders a dark image with
// exit status 0, so the render warns from this probe and reports it.
#pragma once
#include <utility>
#include <vector>

#include "core/scene.h"
#include "solvers/geometry/scene_geometry.h"

namespace radsim {

struct ViewProbe {
    int rays = 0, front = 0, back = 0, miss = 0;
    // (material, rays) of the back hits, most rays first.
    std::vector<std::pair<int, int>> back_materials;
    double share(int n) const { return rays > 0 ? double(n) / rays : 0.0; }
    // Of the rays that met a surface, the share that met a back face.
    double back_share_of_hits() const {
        return front + back > 0 ? double(back) / double(front + back) : 0.0;
    }
    bool sees_nothing() const { return rays > 0 && miss == rays; }
    // A tenth or more of the surfaces in view are backs: black areas that
    // size are what a user sees and cannot explain (a camera at eye height
    // sees an inside-out ceiling as about a sixth of a room's view; sensors
    // facing up, SensorReading::faces_backs, take a fifth).
    bool sees_backs() const { return back > 0 && 10 * back >= front + back; }
};

// Rays through the centres of an nx x ny grid over the image.
ViewProbe probe_view(const SceneGeometry& geo, const Camera& cam, int nx = 64, int ny = 48);

}  // namespace radsim
