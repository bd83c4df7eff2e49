# The Python module (interface.md, "Additions", Python): the package
# build/<preset>/python/radsim, the pure-Python layer beside the pybind11
# extension _radsim. Debian's python3 (/usr/bin/python3), whose numpy and
# pybind11 the set-up command installs.
if(EXISTS /usr/bin/python3 AND NOT Python_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

set(RADSIM_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/radsim)
pybind11_add_module(_radsim module.cpp)
target_link_libraries(_radsim PRIVATE radsim_app radsim_warnings)
set_target_properties(_radsim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${RADSIM_PYTHON_DIR})
# The package's Python files, copied beside the extension at each build.
file(GLOB RADSIM_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/radsim/*.py)
foreach(src ${RADSIM_PY_SOURCES})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${RADSIM_PYTHON_DIR}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${RADSIM_PYTHON_DIR}/${name}
                     DEPENDS ${src})
  list(APPEND RADSIM_PY_OUTPUTS ${RADSIM_PYTHON_DIR}/${name})
endforeach()
add_custom_target(radsim_python_package ALL DEPENDS ${RADSIM_PY_OUTPUTS})
add_dependencies(_radsim radsim_python_package)

if(RADSIM_BUILD_TESTS)
  # pytest with the package built here first on the path (python/tests), and
  # IfcOpenShell where scripts/install-ifcopenshell.sh put it.
  add_test(NAME Python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(Python.pytest PROPERTIES
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python:${PROJECT_SOURCE_DIR}/.pydeps-ifc;RADSIM_DATA=${PROJECT_SOURCE_DIR}/data"
                       WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
endif()
