# radsim_viewer: VTK writers (patches.vtp, sensor sets, PNG) and `radsim view`.
# VTK is private: the headers here include only the core and the standard library.
find_package(X11 REQUIRED)  # XOpenDisplay: check for a display before VTK would abort

add_library(radsim_viewer vtk_output.cpp viewer.cpp chart.cpp colour_range.cpp sensor_cells.cpp)
target_link_libraries(radsim_viewer
  PUBLIC radsim_core
  PRIVATE ${VTK_LIBRARIES} X11::X11 radsim_warnings)
vtk_module_autoinit(TARGETS radsim_viewer MODULES ${VTK_LIBRARIES})
