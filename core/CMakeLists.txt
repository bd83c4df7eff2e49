add_library(radsim_core
  util.cpp scene.cpp patches.cpp output_file.cpp
  scene_reader.cpp obj_reader.cpp
  ray_tracer.cpp embree_tracer.cpp brute_tracer.cpp box_tree.cpp
  image.cpp exr_image.cpp bitmap_font.cpp radiance_export.cpp
  photometric_web.cpp photometric_reader.cpp ies_reader.cpp ldt_reader.cpp luminaire.cpp sky.cpp solar_position.cpp glazing.cpp)
target_link_libraries(radsim_core
  PUBLIC Threads::Threads radsim_isa
  PRIVATE radsim_warnings embree nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader TBB::tbb
          OpenEXR::OpenEXR ${NOVA_LIBRARY})
