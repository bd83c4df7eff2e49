# The solve pipeline (load -> mesh -> form factors -> solve -> sensors) and its
# checkpoints: the library that the command line and the benchmarks share.
add_library(radsim_pipeline pipeline.cpp checkpoint.cpp bundled_data.cpp exit_status.cpp reuse.cpp reuse_file.cpp mesh_bytes.cpp stored_solution.cpp error_estimate.cpp)
target_link_libraries(radsim_pipeline PUBLIC radsim_solvers PRIVATE radsim_warnings)
target_compile_definitions(radsim_pipeline PRIVATE RADSIM_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
