# The Python module `vsrobust` (pybind11 from Debian's pybind11-dev): the compiled part
# vsrobust/_vsrobust*.so and the package's Python files, assembled in <build>/python so that
#   PYTHONPATH=<build>/python python3 -c "import vsrobust"
# works from the build tree; `cmake --install` puts the package in the prefix's
# VSROBUST_PYTHON_INSTALL_DIR (default lib/python3.X/site-packages).
find_package(pybind11 2.6 CONFIG REQUIRED)

set(VSROBUST_PYTHON_BUILD_DIR ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/vsrobust)

# NO_EXTRAS: no LTO (a long link for nothing measurable) and no strip; hidden visibility set here.
pybind11_add_module(vsrobust_python MODULE NO_EXTRAS src/module.cpp)
set_target_properties(vsrobust_python PROPERTIES
  OUTPUT_NAME _vsrobust
  LIBRARY_OUTPUT_DIRECTORY ${package_dir}
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(vsrobust_python PRIVATE vsrobust_core vsrobust_warnings)
# src/ for experiment_archive.hpp (the distributions as the experiment file writes them).
target_include_directories(vsrobust_python PRIVATE ${PROJECT_SOURCE_DIR}/src)

set(package_files __init__.py __init__.pyi _errors.py py.typed)
foreach(f IN LISTS package_files)
  configure_file(vsrobust/${f} ${package_dir}/${f} COPYONLY)
endforeach()

execute_process(
  COMMAND ${Python3_EXECUTABLE} -c
          "import os, sysconfig; print(os.path.relpath(sysconfig.get_path('platlib', 'posix_prefix', vars={'platbase': '/P', 'base': '/P'}), '/P'))"
  OUTPUT_VARIABLE default_install_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
set(VSROBUST_PYTHON_INSTALL_DIR "${default_install_dir}" CACHE STRING
    "Where `cmake --install` puts the Python package, relative to the prefix (or absolute)")
install(TARGETS vsrobust_python LIBRARY DESTINATION ${VSROBUST_PYTHON_INSTALL_DIR}/vsrobust)
list(TRANSFORM package_files PREPEND vsrobust/)
install(FILES ${package_files} DESTINATION ${VSROBUST_PYTHON_INSTALL_DIR}/vsrobust)
