# The `kdrrf` Python module (pybind11; docs/python.md): built into build/python/, so that
# `PYTHONPATH=build/python python3 -c 'import kdrrf'` works, and installed by
# `cmake --install build --component python` into KDRRF_PYTHON_INSTALL_DIR.
file(GLOB KDRRF_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no link-time optimisation (it tripled the link time for no measurable gain here).
pybind11_add_module(kdrrf_python MODULE NO_EXTRAS ${KDRRF_PYTHON_SOURCES})
target_link_libraries(kdrrf_python PRIVATE kdrrf_core)
target_compile_options(kdrrf_python PRIVATE -Wall -Wextra)
set_target_properties(kdrrf_python PROPERTIES OUTPUT_NAME kdrrf LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)

# Where `cmake --install` puts the module: the interpreter's own site-packages by default (a
# virtual environment's when CMake was configured with its python3), or any folder on sys.path.
set(KDRRF_PYTHON_INSTALL_DIR "${Python3_SITEARCH}" CACHE PATH "Where `cmake --install --component python` puts kdrrf")
install(TARGETS kdrrf_python LIBRARY DESTINATION "${KDRRF_PYTHON_INSTALL_DIR}" COMPONENT python EXCLUDE_FROM_ALL)
# Type stubs as a stub package (kdrrf-stubs/__init__.pyi), which type checkers and editors find
# beside the module; a copy in the build tree serves PYTHONPATH=build/python.
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/kdrrf-stubs DESTINATION "${KDRRF_PYTHON_INSTALL_DIR}" COMPONENT python
        EXCLUDE_FROM_ALL)
file(COPY ${CMAKE_CURRENT_SOURCE_DIR}/kdrrf-stubs DESTINATION ${CMAKE_BINARY_DIR}/python)

# pytest (python/tests) and the examples, with the same interpreter the module was built for.
if(KDRRF_BUILD_TESTS)
  add_test(NAME Python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(Python.pytest PROPERTIES
    LABELS python
    TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;KDRRF_SOURCE_DIR=${CMAKE_SOURCE_DIR};KDRRF_BINARY=$<TARGET_FILE:kdrrf>;MPLBACKEND=Agg")
endif()
