# The `radsim` command: solve, render, view. `radsim bench` runs radsim-bench,
# built beside it from bench/ (the studies are not part of this program).
add_library(radsim_app progress_display.cpp solve_command.cpp render_command.cpp html_report.cpp)
target_link_libraries(radsim_app PUBLIC radsim_pipeline radsim_viewer nlohmann_json::nlohmann_json PRIVATE radsim_warnings)

add_executable(radsim main.cpp)
target_link_libraries(radsim PRIVATE radsim_app CLI11::CLI11 radsim_warnings)
target_compile_definitions(radsim PRIVATE RADSIM_VERSION="${PROJECT_VERSION}")
