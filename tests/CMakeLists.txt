include(GoogleTest)

# One test executable per concept; each links only what it tests.
function(radsim_test name)
  cmake_parse_arguments(T "SERIAL" "" "" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE radsim_pipeline GTest::gtest_main radsim_warnings)
  target_compile_definitions(${name} PRIVATE
    RADSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RADSIM_BINARY="$<TARGET_FILE:radsim>")
  if(T_SERIAL)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
  endif()
endfunction()

radsim_test(test_scene_input test_scene_input.cpp)
radsim_test(test_meshing test_meshing.cpp)
radsim_test(test_ray_tracer test_ray_tracer.cpp)
radsim_test(test_form_factors test_form_factors.cpp)
radsim_test(test_orientation test_orientation.cpp)
radsim_test(test_radiosity test_radiosity.cpp)
radsim_test(test_sensors test_sensors.cpp)
radsim_test(test_shaft test_shaft.cpp)
radsim_test(test_sampling test_sampling.cpp)
radsim_test(test_random_streams test_random_streams.cpp)
radsim_test(test_path_tracer test_path_tracer.cpp)
radsim_test(test_views test_views.cpp)
radsim_test(test_radiance_export test_radiance_export.cpp)
# Tests that open X connections run one at a time: two OpenGL clients at once
# on one Xvfb have failed under AddressSanitizer.
radsim_test(test_pipeline test_pipeline.cpp)
radsim_test(test_cli test_cli.cpp SERIAL)
add_dependencies(test_cli radsim radsim-bench)

if(RADSIM_WITH_VIEWER)
  radsim_test(test_viewer test_viewer.cpp SERIAL)
  target_link_libraries(test_viewer PRIVATE radsim_viewer ${VTK_LIBRARIES})
  vtk_module_autoinit(TARGETS test_viewer MODULES ${VTK_LIBRARIES})
endif()
radsim_test(test_reliability test_reliability.cpp)
target_link_libraries(test_reliability PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_reliability radsim radsim-bench)
