// Wavefront OBJ (+ MTL) into input polygons. Strict: every bad line is an
// InputError naming "file.obj:LINE".
#pragma once
#include <string>

#include "core/scene.h"

namespace radsim {

struct ObjOptions {
    int default_material = -1;  // for faces with no usemtl
    double scale = 1.0;         // scene units to metres
    // Applied after scaling: p' = R p + t
    double rotation[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    Vec3 translation;
};

struct ObjStats {
    size_t faces = 0, degenerate_faces = 0;
    size_t warped_faces = 0;  // not planar: split into triangles (a warning on the scene)
    size_t first_warped_line = 0;
    double worst_warp = 0;  // m off the face's plane
};

// Appends the OBJ's faces to the scene; materials named by usemtl are looked
// up in the scene, then in the OBJ's MTL libraries (Kd, Ke), which are added.
ObjStats read_obj(const std::string& path, const ObjOptions& opt, Scene& scene);
// The same for OBJ text in memory, reported as if read from `path`.
ObjStats read_obj_text(const std::string& text, const std::string& path, const ObjOptions& opt,
                       Scene& scene);

}  // namespace radsim
