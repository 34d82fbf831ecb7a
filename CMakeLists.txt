cmake_minimum_required(VERSION 3.18)
project(Diskify VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(DISKIFY_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(DISKIFY_TOP_LEVEL ON)
endif()
option(DISKIFY_BUILD_TOOLS "Build the diskify-* command-line tools" ${DISKIFY_TOP_LEVEL})
option(DISKIFY_BUILD_TESTS "Build the doctest test suite" ${DISKIFY_TOP_LEVEL})
option(DISKIFY_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" ON)
option(DISKIFY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DISKIFY_BUILD_PYTHON "Build the Python module (python/) and the Blender add-on (blender/)" OFF)
option(DISKIFY_BUILD_FUZZERS "Build the libFuzzer targets of fuzz/ (clang; ASan + UBSan)" OFF)

find_package(OpenMesh REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.71 REQUIRED)
find_package(TinyGLTF REQUIRED)  # Debian ships tinygltf as a shared library
find_package(OpenMP REQUIRED)  # threads over charts (GCC's libgomp; clang: libomp-14-dev)
find_library(DISKIFY_STB_LIBRARY stb REQUIRED)  # stb_image_write (libstb-dev)

include(cmake/DiskifyWarnings.cmake)

if(DISKIFY_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DISKIFY_BUILD_FUZZERS needs clang (-DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  # Coverage instrumentation and the sanitizers for everything built here, the library included;
  # the fuzz targets link libFuzzer itself (fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_library(diskify STATIC
  lib/io/read.cpp
  lib/io/obj.cpp
  lib/io/off.cpp
  lib/io/ply.cpp
  lib/io/stl.cpp
  lib/io/write.cpp
  lib/repair.cpp
  lib/topology.cpp
  lib/dual_graph.cpp
  lib/voronoi.cpp
  lib/refine.cpp
  lib/merge.cpp
  lib/smooth_seams.cpp
  lib/parameterize/parameterize.cpp
  lib/parameterize/boundary.cpp
  lib/parameterize/fixed_boundary.cpp
  lib/parameterize/lscm.cpp
  lib/parameterize/arap.cpp
  lib/parameterize/slim.cpp
  lib/parameterize/amg.cpp
  lib/parameterize/sparse_lu.cpp
  lib/pack.cpp
  lib/segment.cpp
  lib/cut_graph.cpp
  lib/cut.cpp
  lib/metrics.cpp
  lib/export.cpp
  lib/render.cpp
  lib/squeeze.cpp
  lib/detail/chart_split.cpp
  lib/overlap.cpp
  lib/split_charts.cpp
  lib/cone_cuts.cpp
  lib/atlas.cpp
  lib/zero_area.cpp
)
add_library(diskify::diskify ALIAS diskify)
target_include_directories(diskify PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_include_directories(diskify PRIVATE ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(diskify PUBLIC OpenMeshCore Eigen3::Eigen Boost::headers OpenMP::OpenMP_CXX)
target_link_libraries(diskify PRIVATE TinyGLTF::TinyGLTF ${DISKIFY_STB_LIBRARY})
target_compile_definitions(diskify PUBLIC _USE_MATH_DEFINES)
diskify_set_warnings(diskify)
set_target_properties(diskify PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(DISKIFY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  target_compile_options(diskify PUBLIC -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(diskify PUBLIC -fsanitize=address,undefined)
endif()

if(DISKIFY_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

if(DISKIFY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(DISKIFY_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(DISKIFY_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

include(cmake/DiskifyInstall.cmake)
