// Where the bundled scenes (data/) are: $RADSIM_DATA_DIR, else the source
// tree's data/ as configured.
#pragma once
#include <string>

namespace radsim {

std::string bundled_data_dir();
// The bundled Cornell box, the scene of `radsim solve` without a SCENE.
std::string bundled_scene_path();

}  // namespace radsim
