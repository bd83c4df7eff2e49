# The solvers, one library per family; each links only the families below it,
# so a dependency the wrong way round fails to link:
#   geometry <- lights <- radiosity <- sensors
#                          radiosity <- hierarchical
#   geometry <- lights <- views
add_library(radsim_geometry geometry/scene_geometry.cpp geometry/visibility.cpp geometry/shaft.cpp
            geometry/occluder.cpp geometry/closed_rooms.cpp)
target_link_libraries(radsim_geometry PUBLIC radsim_meshing radsim_core TBB::tbb PRIVATE radsim_warnings)

add_library(radsim_lights lights/direct_light.cpp lights/light_sampler.cpp lights/next_event.cpp
            lights/point_lights.cpp lights/sky_light.cpp lights/intensity_sampler.cpp
            lights/emission_sampler.cpp)
target_link_libraries(radsim_lights PUBLIC radsim_geometry PRIVATE radsim_warnings)

add_library(radsim_radiosity radiosity/form_factors.cpp radiosity/direct_pass.cpp
            radiosity/hemisphere_rows.cpp radiosity/assembly.cpp radiosity/row_balance.cpp
            radiosity/near_pairs.cpp radiosity/radiosity_solver.cpp radiosity/matrix_free.cpp
            radiosity/orientation.cpp radiosity/hemicube.cpp)
target_link_libraries(radsim_radiosity PUBLIC radsim_lights Eigen3::Eigen PRIVATE radsim_warnings)

add_library(radsim_sensors sensors/sensors.cpp sensors/stratified_gather.cpp)
target_link_libraries(radsim_sensors PUBLIC radsim_radiosity PRIVATE radsim_warnings)

# Hierarchical radiosity with clustering: the same geometry layer, its own element tree.
add_library(radsim_hierarchical hierarchical/hierarchy.cpp hierarchical/link_estimate.cpp
            hierarchical/hierarchical_solver.cpp hierarchical/mean_free_path.cpp)
target_link_libraries(radsim_hierarchical PUBLIC radsim_radiosity PRIVATE radsim_warnings)

add_library(radsim_views views/path_tracer.cpp views/final_gather.cpp views/view_probe.cpp
            views/light_tracer.cpp views/bidirectional.cpp views/progressive.cpp
            views/photon_map.cpp views/photon_mapper.cpp)
# CGAL's kd-tree in views/photon_map.cpp only.
target_link_libraries(radsim_views PUBLIC radsim_lights PRIVATE CGAL::CGAL radsim_warnings)

# All of them, for the pipeline and the tests.
add_library(radsim_solvers INTERFACE)
target_link_libraries(radsim_solvers INTERFACE radsim_sensors radsim_hierarchical radsim_views)
