# Benchmarks: Google Benchmark for the ray-tracing layer; radsim-bench for run
# time against error of the solvers, sensors and views (`radsim bench WHAT`
# runs it). Built beside the radsim binary, in build/<preset>/cli/.
if(RADSIM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(bench_raytracer bench_raytracer.cpp)
  target_link_libraries(bench_raytracer PRIVATE radsim_solvers benchmark::benchmark embree TBB::tbb)
  target_compile_definitions(bench_raytracer PRIVATE RADSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

add_executable(radsim-bench radsim_bench.cpp bench_solvers.cpp bench_views.cpp bench_switches.cpp bench_util.cpp bench_effort.cpp
               bench_scaling.cpp bench_direct.cpp bench_sensors.cpp bench_rooms.cpp bench_hemicube.cpp)
target_link_libraries(radsim-bench PRIVATE radsim_pipeline radsim_viewer CLI11::CLI11 radsim_warnings
                      nlohmann_json::nlohmann_json)
set_target_properties(radsim-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/cli)
