#include "pipeline/bundled_data.h"

#include <cstdlib>

#ifndef RADSIM_DATA_DIR
#define RADSIM_DATA_DIR "data"
#endif

namespace radsim {

std::string bundled_data_dir() {
    const char* env = std::getenv("RADSIM_DATA_DIR");
    return env && *env ? env : RADSIM_DATA_DIR;
}

std::string bundled_scene_path() { return bundled_data_dir() + "/cornell-box/scene.json"; }

}  // namespace radsim
