// Scenes for the view tests (test_light_paths, test_photon_map,
// test_progressive): a scene meshed with its geometry and luminaires, and
// the white furnace with a camera near one corner (every radiance in it is
// L_e / (1 - rho)).
#pragma once
#include <memory>
#include <utility>

#include "core/photometry.h"
#include "core/scene.h"
#include "meshing/mesher.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/lights/point_lights.h"
#include "test_util.h"

namespace radsim::test {

struct MeshedScene {
    Scene scene;
    PatchMesh mesh;
    std::unique_ptr<SceneGeometry> geo;
    std::unique_ptr<PointLights> lights;  // null without luminaires
    MeshedScene(Scene s, double patch_area) : scene(std::move(s)) {
        MeshingOptions mo;
        mo.max_patch_area = patch_area;
        mesh = mesh_scene(scene, mo);
        geo = std::make_unique<SceneGeometry>(mesh);
        if (!scene.luminaires.empty())
            lights = std::make_unique<PointLights>(scene.luminaires, *geo);
    }
};

// A closed unit box that emits L_e (radiance) and reflects rho everywhere.
inline Scene furnace_scene(double rho, double le) {
    Scene scene;
    scene.name = "furnace";
    const int mat = grey(scene, "glow", rho, kPi * le);  // exitance M = pi L_e
    scene.add_box({0, 0, 0}, {1, 1, 1}, mat, true, "furnace");
    return scene;
}

// From near a corner, so that the view takes in edges and corners.
inline Camera furnace_camera(int width, int height) {
    Camera c;
    c.name = "test";
    c.eye = {0.2, 0.15, 0.3};
    c.target = {0.9, 0.8, 0.6};
    c.up = {0, 0, 1};
    c.fov_deg = 90;
    c.width = width;
    c.height = height;
    return c;
}

}  // namespace radsim::test
