cmake_minimum_required(VERSION 3.25)
project(kdrrf VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(mujoco REQUIRED)
find_package(ompl REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
# cairo (viz/): one drawing code path for SVG and PNG pictures of runs.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
# perception/ (--perception camera): EGL for a headless GL context on Mesa's software renderer,
# libpng for the tag textures and camera pictures, libapriltag for detection and tag pose.
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(APRILTAG REQUIRED IMPORTED_TARGET apriltag)

# The robot MJCF lives in models/ as a file users can read; it is compiled into the library so
# that the binary needs no data directory at run time.
file(READ ${CMAKE_SOURCE_DIR}/models/panda_body.xml KDRRF_PANDA_BODY_XML)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/models/panda_body.xml)
configure_file(src/kdrrf/model/panda_mjcf.cpp.in ${CMAKE_BINARY_DIR}/generated/panda_mjcf.cpp @ONLY)

# The replay page's script (viewer/, docs/viewer.md): `npm ci` installs the pinned three.js, esbuild
# and playwright-core (viewer/package-lock.json) into the build tree, esbuild bundles viewer/src into
# one script, and cmake/embed_viewer_bundle.cmake turns that into a C++ source of kdrrf_core, so
# that `kdrrf view` writes pages that work offline. Editing viewer/src rebuilds the bundle.
find_program(NODE_EXECUTABLE node REQUIRED)
find_program(NPM_EXECUTABLE npm REQUIRED)
set(KDRRF_VIEWER_BUILD_DIR ${CMAKE_BINARY_DIR}/viewer)
set(KDRRF_VIEWER_NODE_MODULES ${KDRRF_VIEWER_BUILD_DIR}/node_modules)
file(MAKE_DIRECTORY ${KDRRF_VIEWER_BUILD_DIR})
add_custom_command(
  OUTPUT ${KDRRF_VIEWER_BUILD_DIR}/npm-ci.stamp
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_SOURCE_DIR}/viewer/package.json ${CMAKE_SOURCE_DIR}/viewer/package-lock.json
          ${KDRRF_VIEWER_BUILD_DIR}
  # --ignore-scripts: esbuild's optional postinstall only speeds up its start; nothing else has one.
  COMMAND ${NPM_EXECUTABLE} ci --no-audit --no-fund --ignore-scripts --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${KDRRF_VIEWER_BUILD_DIR}/npm-ci.stamp
  WORKING_DIRECTORY ${KDRRF_VIEWER_BUILD_DIR}
  DEPENDS ${CMAKE_SOURCE_DIR}/viewer/package.json ${CMAKE_SOURCE_DIR}/viewer/package-lock.json
  COMMENT "viewer: npm ci (three, esbuild, playwright-core)"
  VERBATIM)
file(GLOB KDRRF_VIEWER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/viewer/src/*)
add_custom_command(
  OUTPUT ${KDRRF_VIEWER_BUILD_DIR}/viewer.bundle.js
  # NODE_PATH: the sources in viewer/src import packages installed in the build tree.
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${KDRRF_VIEWER_NODE_MODULES}
          ${KDRRF_VIEWER_NODE_MODULES}/.bin/esbuild ${CMAKE_SOURCE_DIR}/viewer/src/main.js --bundle --format=iife
          --minify --target=es2020 --loader:.css=text --log-level=warning
          --outfile=${KDRRF_VIEWER_BUILD_DIR}/viewer.bundle.js
  DEPENDS ${KDRRF_VIEWER_BUILD_DIR}/npm-ci.stamp ${KDRRF_VIEWER_SOURCES}
  COMMENT "viewer: esbuild viewer/src -> viewer/viewer.bundle.js"
  VERBATIM)
add_custom_command(
  OUTPUT ${CMAKE_BINARY_DIR}/generated/viewer_bundle.cpp
  COMMAND ${CMAKE_COMMAND} -DINPUT=${KDRRF_VIEWER_BUILD_DIR}/viewer.bundle.js
          -DOUTPUT=${CMAKE_BINARY_DIR}/generated/viewer_bundle.cpp -P ${CMAKE_SOURCE_DIR}/cmake/embed_viewer_bundle.cmake
  DEPENDS ${KDRRF_VIEWER_BUILD_DIR}/viewer.bundle.js ${CMAKE_SOURCE_DIR}/cmake/embed_viewer_bundle.cmake
  COMMENT "viewer: embed the bundle in generated/viewer_bundle.cpp"
  VERBATIM)

# The version (kdrrf/version.h): project(VERSION) is its one source.
configure_file(src/kdrrf/version.h.in ${CMAKE_BINARY_DIR}/generated/kdrrf/version.h @ONLY)

file(GLOB_RECURSE KDRRF_SOURCES CONFIGURE_DEPENDS src/kdrrf/*.cpp)
list(FILTER KDRRF_SOURCES EXCLUDE REGEX ".*/cli/.*")
# The library's objects, compiled once: kdrrf_core (static) links them into the tool, the tests and
# the Python module; kdrrf_library (shared, libkdrrf.so) is what `cmake --install` gives users.
add_library(kdrrf_objects OBJECT ${KDRRF_SOURCES} ${CMAKE_BINARY_DIR}/generated/panda_mjcf.cpp
                                 ${CMAKE_BINARY_DIR}/generated/viewer_bundle.cpp
                                 ${CMAKE_BINARY_DIR}/generated/git_commit.cpp)
set_target_properties(kdrrf_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(kdrrf_objects PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated)
target_include_directories(kdrrf_objects SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS})
# What the public headers need (cmake/public_headers.cmake), then what only the sources do.
set(KDRRF_PUBLIC_DEPENDENCIES mujoco::mujoco Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)
set(KDRRF_PRIVATE_DEPENDENCIES ${OMPL_LIBRARIES} yaml-cpp fmt::fmt PkgConfig::CAIRO PkgConfig::EGL PkgConfig::LIBPNG
                               PkgConfig::APRILTAG)
target_link_libraries(kdrrf_objects PUBLIC ${KDRRF_PUBLIC_DEPENDENCIES} ${KDRRF_PRIVATE_DEPENDENCIES})
target_compile_options(kdrrf_objects PRIVATE -Wall -Wextra)
add_library(kdrrf_core STATIC)
target_link_libraries(kdrrf_core PUBLIC kdrrf_objects)
# Results lines carry the commit that was built (bench/version.h), so that a report can say which
# code produced its figures. The target runs at every build; see cmake/git_commit.cmake.
add_custom_target(kdrrf_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DOUTPUT=${CMAKE_BINARY_DIR}/generated/git_commit.cpp -P ${CMAKE_SOURCE_DIR}/cmake/git_commit.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/git_commit.cpp
  COMMENT "git: the built commit in generated/git_commit.cpp"
  VERBATIM)
add_dependencies(kdrrf_objects kdrrf_git_commit)

file(GLOB KDRRF_CLI_SOURCES CONFIGURE_DEPENDS src/kdrrf/cli/*.cpp)
add_executable(kdrrf ${KDRRF_CLI_SOURCES})
target_link_libraries(kdrrf PRIVATE kdrrf_core CLI11::CLI11)
target_compile_options(kdrrf PRIVATE -Wall -Wextra)

option(KDRRF_BUILD_TESTS "Build the GoogleTest suite" ON)

# The Python module (python/, docs/python.md), on by default when pybind11 and Python's headers are
# there. Built for Debian's /usr/bin/python3 unless -DPython3_EXECUTABLE names another (a pyenv
# python3 first on PATH would lack Debian's numpy and pybind11).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
# On by default: a machine without pybind11 fails here, with the packages to install, rather than
# building and testing less without a word. -DKDRRF_BUILD_PYTHON=OFF builds without the module.
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG QUIET)
option(KDRRF_BUILD_PYTHON "Build the kdrrf Python module (pybind11)" ON)
if(KDRRF_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB KDRRF_TEST_SOURCES CONFIGURE_DEPENDS tests/*_test.cpp)
  foreach(src ${KDRRF_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src} tests/test_main.cpp)
    target_link_libraries(${name} PRIVATE kdrrf_core GTest::gtest)
    target_compile_options(${name} PRIVATE -Wall -Wextra)
    target_compile_definitions(${name} PRIVATE KDRRF_BINARY="$<TARGET_FILE:kdrrf>" KDRRF_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    add_dependencies(${name} kdrrf)
    # perception_test renders with Mesa (EGL, llvmpipe): label "gl", so that scripts/sanitize.sh can
    # leave it out (see there).
    if(name STREQUAL "perception_test")
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS gl)
    else()
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
    endif()
  endforeach()

  # The replay page in a real browser: Debian's Chromium, headless, driven by playwright-core.
  find_program(CHROMIUM_EXECUTABLE chromium REQUIRED)
  add_test(NAME Viewer.BrowserReplay
           COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_SOURCE_DIR}/tests/viewer/viewer.test.mjs)
  # The camera view (kdrrf view --camera) renders with Mesa: label "gl", as perception_test.
  add_test(NAME Viewer.BrowserCameraReplay
           COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_SOURCE_DIR}/tests/viewer/camera.test.mjs)
  set_tests_properties(Viewer.BrowserReplay Viewer.BrowserCameraReplay PROPERTIES
    TIMEOUT 600
    ENVIRONMENT "KDRRF_BINARY=$<TARGET_FILE:kdrrf>;KDRRF_SOURCE_DIR=${CMAKE_SOURCE_DIR};KDRRF_BUILD_DIR=${CMAKE_BINARY_DIR};KDRRF_VIEWER_NODE_MODULES=${KDRRF_VIEWER_NODE_MODULES};KDRRF_CHROMIUM=${CHROMIUM_EXECUTABLE}")
  set_tests_properties(Viewer.BrowserCameraReplay PROPERTIES LABELS gl)

  # docs/results.md and the README's Table I are generated from the published results
  # (scripts/results-page.sh): fails, with the difference, when either is not what this build's
  # `kdrrf bench report` makes of the data.
  add_test(NAME Docs.ResultsPageIsGenerated
           COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/results-page.sh --check)
  set_tests_properties(Docs.ResultsPageIsGenerated PROPERTIES
    TIMEOUT 120
    ENVIRONMENT "KDRRF_BINARY=$<TARGET_FILE:kdrrf>")
  # The tree speaks of the product only (scripts/check-words.sh lists what it refuses).
  add_test(NAME Docs.OnlyTheProductsWords COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/check-words.sh)
endif()

# libFuzzer harnesses (fuzz/, scripts/fuzz.sh): with Debian's clang, the whole build instrumented
# for coverage with ASan and UBSan (-fsanitize=fuzzer-no-link,address,undefined in CMAKE_CXX_FLAGS),
# each harness linked with -fsanitize=fuzzer.
option(KDRRF_BUILD_FUZZERS "Build the libFuzzer harnesses (clang only)" OFF)
if(KDRRF_BUILD_FUZZERS)
  file(GLOB KDRRF_FUZZ_SOURCES CONFIGURE_DEPENDS fuzz/fuzz_*.cpp)
  foreach(src ${KDRRF_FUZZ_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE kdrrf_core)
    target_compile_options(${name} PRIVATE -Wall -Wextra)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

option(KDRRF_BUILD_BENCHMARKS "Build the Google Benchmark binaries (perf/)" ON)
if(KDRRF_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB KDRRF_PERF_SOURCES CONFIGURE_DEPENDS perf/*.cpp)
  foreach(src ${KDRRF_PERF_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src} perf/support/benchmark_main.cpp)
    target_link_libraries(${name} PRIVATE kdrrf_core benchmark::benchmark)
    target_compile_options(${name} PRIVATE -Wall -Wextra)
  endforeach()
endif()

if(KDRRF_BUILD_PYTHON)
  if(NOT (Python3_FOUND AND pybind11_FOUND))
    message(FATAL_ERROR "The Python module needs pybind11-dev, python3-pybind11 and python3-dev "
                        "(scripts/install-deps.sh installs them); -DKDRRF_BUILD_PYTHON=OFF builds without it")
  endif()
  add_subdirectory(python)
endif()

# Installation (docs/install.md): the shared library with its public headers and a CMake package
# (find_package(kdrrf) -> kdrrf::kdrrf), a pkg-config file, the tool, the Panda model and example
# scenes under share/kdrrf, the docs; `cpack -G DEB` packs the same into a .deb.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(cmake/public_headers.cmake)
add_library(kdrrf_library SHARED $<TARGET_OBJECTS:kdrrf_objects>)
add_library(kdrrf::kdrrf ALIAS kdrrf_library)
# 0.x: a minor release may change the ABI, so the SONAME carries it (libkdrrf.so.0.2).
set_target_properties(kdrrf_library PROPERTIES OUTPUT_NAME kdrrf EXPORT_NAME kdrrf VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_include_directories(kdrrf_library PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/src>
                           $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(kdrrf_library SYSTEM PUBLIC $<BUILD_INTERFACE:${OMPL_INCLUDE_DIR}>)
target_link_libraries(kdrrf_library PUBLIC ${KDRRF_PUBLIC_DEPENDENCIES} PRIVATE ${KDRRF_PRIVATE_DEPENDENCIES})
target_compile_features(kdrrf_library PUBLIC cxx_std_20)
set(KDRRF_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/kdrrf)
install(TARGETS kdrrf_library EXPORT kdrrfTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime NAMELINK_COMPONENT development)
foreach(header ${KDRRF_PUBLIC_HEADERS})
  get_filename_component(dir ${header} DIRECTORY)
  install(FILES src/${header} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${dir} COMPONENT development)
endforeach()
install(FILES ${CMAKE_BINARY_DIR}/generated/kdrrf/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/kdrrf
        COMPONENT development)
install(EXPORT kdrrfTargets NAMESPACE kdrrf:: DESTINATION ${KDRRF_CMAKE_DIR} COMPONENT development)
configure_package_config_file(cmake/kdrrfConfig.cmake.in ${CMAKE_BINARY_DIR}/kdrrfConfig.cmake
                              INSTALL_DESTINATION ${KDRRF_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/kdrrfConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/kdrrfConfig.cmake ${CMAKE_BINARY_DIR}/kdrrfConfigVersion.cmake
        DESTINATION ${KDRRF_CMAKE_DIR} COMPONENT development)
# kdrrf.pc names its prefix relative to where it is installed, so that any --prefix works.
file(RELATIVE_PATH KDRRF_PC_UP /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
configure_file(cmake/kdrrf.pc.in ${CMAKE_BINARY_DIR}/kdrrf.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/kdrrf.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT development)
# The installed tool finds nothing through the source tree: the Panda model and the viewer are
# compiled in. models/ and scenes/ are installed for users to read and start from.
install(TARGETS kdrrf RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/kdrrf/models COMPONENT runtime)
install(DIRECTORY scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/kdrrf/scenes COMPONENT runtime)
install(FILES README.md CHANGELOG.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime PATTERN experiments EXCLUDE)

# The Debian package: one kdrrf_<version>_amd64.deb with the runtime and development components;
# dpkg-shlibdeps computes its dependencies from the installed binaries.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME kdrrf)
set(CPACK_PACKAGE_VENDOR "kdrrf developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Kinodynamic rapidly-exploring random forests for nonprehensile rearrangement")
set(CPACK_PACKAGE_CONTACT "kdrrf developers <kdrrf@localhost>")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# The headers include these packages' headers: a user who builds against kdrrf needs them.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libmujoco-dev, libqhull-dev, libompl-dev, libeigen3-dev, nlohmann-json3-dev")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)
