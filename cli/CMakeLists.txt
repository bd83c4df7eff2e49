add_library(radsim_app pipeline.cpp progress_display.cpp solve_command.cpp render_command.cpp html_report.cpp checkpoint.cpp bench_command.cpp bench_util.cpp bench_effort.cpp bench_scaling.cpp bench_direct.cpp bench_sensors.cpp)
target_link_libraries(radsim_app PUBLIC radsim_solvers radsim_viewer PRIVATE radsim_warnings nlohmann_json::nlohmann_json)
target_compile_definitions(radsim_app PRIVATE RADSIM_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

add_executable(radsim main.cpp)
target_link_libraries(radsim PRIVATE radsim_app CLI11::CLI11 radsim_warnings)
target_compile_definitions(radsim PRIVATE RADSIM_VERSION="${PROJECT_VERSION}")
