add_library(radsim_solvers scene_geometry.cpp shaft.cpp occluder.cpp near_pairs.cpp form_factors.cpp radiosity_solver.cpp sensors.cpp direct_light.cpp matrix_free.cpp light_sampler.cpp path_tracer.cpp final_gather.cpp)
target_link_libraries(radsim_solvers PUBLIC radsim_meshing radsim_core Eigen3::Eigen TBB::tbb PRIVATE radsim_warnings)
