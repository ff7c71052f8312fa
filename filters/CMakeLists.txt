# meshlab-featreg: the core algorithms (a static library with no MeshLab or Qt dependency), their
# GoogleTest unit tests, and the MeshLab filter plugin.
#
#   -DMESHLAB_SRC=<MeshLab 2025.07 source tree>   (scripts/fetch_meshlab_headers.py provides one)
#   -DFEATREG_PRECISION=double|float              double: pymeshlab 2025.7 ("2025.07d");
#                                                 float: MeshLab desktop builds ("2025.07")
#   -DMESHLAB_COMMON_LIB=<libmeshlab-common.so>   linked by the double build (pymeshlab's copy);
#                                                 the float build resolves it in the host MeshLab
#   -DFEATREG_PLUGIN=OFF                          only the core and its tests (no MeshLab headers)
#   -DFEATREG_SANITIZE=ON                         AddressSanitizer and UndefinedBehaviorSanitizer in
#                                                 the core, its tests and the plugin (the plugin then
#                                                 needs the ASan runtime preloaded into its host:
#                                                 see 'make test-sanitize')
cmake_minimum_required(VERSION 3.16)
project(meshlab_featreg CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(FEATREG_PLUGIN "Build the MeshLab plugin" ON)
option(FEATREG_TESTS "Build the core unit tests" ON)
set(FEATREG_PRECISION "double" CACHE STRING "Scalar type of the MeshLab build: double or float")
set(MESHLAB_SRC "" CACHE PATH "MeshLab 2025.07 source tree")
set(MESHLAB_COMMON_LIB "" CACHE FILEPATH "libmeshlab-common.so to link against")
option(FEATREG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(FEATREG_SANITIZE)
  # Every target below (core, unit tests, plugin). Any UB report is fatal, like an ASan one.
  # float-cast-overflow (a double out of an integer's range converted to it) is UB that
  # -fsanitize=undefined leaves out; _GLIBCXX_ASSERTIONS checks std::vector indices against the
  # size, which ASan misses inside the capacity.
  set(FEATREG_SANITIZE_FLAGS -fsanitize=address,undefined,float-cast-overflow
                             -fno-sanitize-recover=undefined,float-cast-overflow
                             -fno-omit-frame-pointer -g)
  add_compile_options(${FEATREG_SANITIZE_FLAGS})
  add_compile_definitions(_GLIBCXX_ASSERTIONS)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

# ---- core -----------------------------------------------------------------------------------
add_library(featreg_core STATIC
  core/mesh_topology.cpp
  core/mesh_checks.cpp
  core/mesh_geometry.cpp
  core/scratch.cpp
  core/canonical_order.cpp
  core/components.cpp
  core/bending_at_scale.cpp
  core/normal_filtering.cpp
  core/spikes.cpp
  core/feature_weights.cpp
  core/raw_regions.cpp
  core/banded_qp.cpp
  core/active_contour.cpp
  core/smooth_regions.cpp
  core/cut_mesh.cpp
  core/feature_curves.cpp
  core/fast_marching.cpp
)
target_include_directories(featreg_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core)
target_compile_options(featreg_core PRIVATE -Wall -Wextra)
find_package(Threads REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
target_link_libraries(featreg_core PUBLIC Threads::Threads Eigen3::Eigen)

if(FEATREG_TESTS)
  find_package(GTest QUIET)
endif()
if(FEATREG_TESTS AND NOT GTest_FOUND)
  message(STATUS "GoogleTest not found (Debian: libgtest-dev): the core unit tests are not built")
elseif(FEATREG_TESTS)
  add_executable(featreg_core_tests
    tests/test_mesh_topology.cpp
    tests/test_feature_weights.cpp
    tests/test_mesh_geometry.cpp
    tests/test_bending_at_scale.cpp
    tests/test_normal_filtering.cpp
    tests/test_fast_atan2.cpp
    tests/test_raw_regions.cpp
    tests/test_banded_qp.cpp
    tests/test_smooth_regions.cpp
    tests/test_cut_mesh.cpp
    tests/test_canonical_order.cpp
    tests/test_feature_curves.cpp
    tests/test_vertex_heap.cpp
    tests/test_closest_point.cpp
    tests/test_fast_marching.cpp
    tests/test_edge_sort.cpp
    tests/test_parallel.cpp
    tests/test_spikes.cpp
    tests/test_scratch.cpp
  )
  target_link_libraries(featreg_core_tests PRIVATE featreg_core GTest::gtest GTest::gtest_main)
  enable_testing()
  include(GoogleTest)
  gtest_discover_tests(featreg_core_tests)
endif()

# ---- MeshLab plugin -------------------------------------------------------------------------
if(FEATREG_PLUGIN)
  if(NOT EXISTS "${MESHLAB_SRC}/src/common/plugins/interfaces/filter_plugin.h")
    message(FATAL_ERROR "MESHLAB_SRC='${MESHLAB_SRC}' is not a MeshLab source tree: "
                        "run scripts/fetch_meshlab_headers.py and pass its output.")
  endif()
  if(FEATREG_PRECISION STREQUAL "double")
    set(FEATREG_ML_VERSION "2025.07d")
  elseif(FEATREG_PRECISION STREQUAL "float")
    set(FEATREG_ML_VERSION "2025.07")
  else()
    message(FATAL_ERROR "FEATREG_PRECISION must be double or float")
  endif()

  set(CMAKE_AUTOMOC ON)
  find_package(Qt5 REQUIRED COMPONENTS Core Gui Widgets OpenGL Xml)

  add_library(filter_featreg MODULE
    plugin/filter_featreg.h
    plugin/filter_featreg.cpp
    plugin/pymeshlab_log.h
    plugin/pymeshlab_log.cpp
    plugin/filter_table.cpp
    plugin/all_stages.cpp
    plugin/mesh_arrays.cpp
    plugin/stale_attributes.cpp
    plugin/stage1_feature_weights.cpp
    plugin/stage2_raw_regions.cpp
    plugin/stage3_smooth_regions.cpp
    plugin/stage4_feature_curves.cpp
  )
  target_include_directories(filter_featreg PRIVATE
    ${MESHLAB_SRC}/src ${MESHLAB_SRC}/src/common ${MESHLAB_SRC}/src/vcglib)
  target_compile_definitions(filter_featreg PRIVATE
    MESHLAB_SCALAR=${FEATREG_PRECISION} MESHLAB_VERSION=${FEATREG_ML_VERSION})
  target_compile_options(filter_featreg PRIVATE -Wno-deprecated-declarations -Wno-deprecated-copy)
  target_link_libraries(filter_featreg PRIVATE featreg_core Qt5::Core Qt5::Gui Qt5::Widgets
                        Qt5::OpenGL Qt5::Xml Eigen3::Eigen)
  if(MESHLAB_COMMON_LIB)
    target_link_libraries(filter_featreg PRIVATE ${MESHLAB_COMMON_LIB})
  endif()
  set_target_properties(filter_featreg PROPERTIES PREFIX "lib" OUTPUT_NAME "filter_featreg")
endif()
