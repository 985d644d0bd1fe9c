# shade: a C++20 renderer of the lecture "Basic Shading Algorithms" (library + CLI).
cmake_minimum_required(VERSION 3.25)
project(shade VERSION 0.1.0 DESCRIPTION "Faithful, measurable, fast shading" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SHADE_BUILD_TESTS "Build the test suite" ON)
option(SHADE_BUILD_BENCH "Build the benchmarks" ON)
option(SHADE_SANITIZED_LOADER_TESTS "Also build the loader tests under ASan and UBSan" ON)
# MPI (docs/distributed.md): `shade render` and `shade grid` under mpirun/srun split their work
# over the ranks. Optional: without it the CLI is built for one process.
find_package(MPI COMPONENTS CXX QUIET)
option(SHADE_MPI "Build the CLI with MPI (needs an MPI implementation, e.g. Open MPI)" ${MPI_CXX_FOUND})
if(SHADE_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "SHADE_MPI=ON but no MPI was found (Debian: libopenmpi-dev openmpi-bin)")
endif()

include(GNUInstallDirs)
include(cmake/ShadeDependencies.cmake)

# No fused multiply-add contraction anywhere: the data-parallel kernels are compiled three times
# (AVX-512, AVX2+FMA and baseline, SHADE_SIMD_KERNEL in src/math/simd.h), and all clones must round
# every operation alike, so that a picture does not depend on the CPU that renders it (an MPI
# frame's tiles may come from different machines). Measured cost on raster-1m: within noise.
add_compile_options(-ffp-contract=off)
# No errno from the math functions (nothing reads it): std::sqrt is then the bare instruction, so
# simd::sqrt_exact's lane-by-lane loop compiles to one vector square root (vsqrtps, correctly
# rounded like sqrtss: the same bits) instead of eight scalar ones, each behind a branch on a
# negative argument.
add_compile_options(-fno-math-errno)

# -Wno-restrict: GCC 12 reports false positives inside std::string concatenation (GCC bug 105329).
set(SHADE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wno-psabi $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

set(SHADE_SOURCES
  src/math/math.cpp
  src/math/error.cpp
  src/math/sampling.cpp
  src/geometry/mesh.cpp
  src/geometry/teapot.cpp
  src/geometry/teapot_data.cpp
  src/shading/shading.cpp
  src/shading/batch_shading.cpp
  src/shading/environment.cpp
  src/shading/texture.cpp
  src/shading/metals_data.cpp
  src/shading/bsdf.cpp
  src/shading/light_sampling.cpp
  src/image/sensor.cpp
  src/image/compare.cpp
  src/scene/scene.cpp
  src/raster/raster.cpp
  src/trace/embree_scene.cpp
  src/trace/whitted.cpp
  src/trace/aov.cpp
  src/trace/lights.cpp
  src/trace/path.cpp
  src/io/files.cpp
  src/io/json.cpp
  src/io/obj.cpp
  src/io/obj_fast.cpp
  src/io/scene_json.cpp
  src/io/scene_objects.cpp
  src/io/scene_overrides.cpp
  src/io/scene_zero_config.cpp
  src/io/image_io.cpp
  src/io/output_file.cpp
  src/io/radiance_hdr.cpp
  src/io/model.cpp
  src/io/model_gltf.cpp
  src/io/model_assimp.cpp
  src/io/model_guards.cpp)
list(TRANSFORM SHADE_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/)

configure_file(cmake/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/shade/version.h @ONLY)

# shade_add_library(name [sanitize]) builds the library from SHADE_SOURCES.
function(shade_add_library name)
  add_library(${name} STATIC ${SHADE_SOURCES})
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${SHADE_STB_INCLUDE_DIR} ${SHADE_TINYGLTF_INCLUDE_DIR})
  target_compile_features(${name} PUBLIC cxx_std_20)
  target_compile_options(${name} PRIVATE ${SHADE_WARNINGS})
  target_link_libraries(${name} PUBLIC TBB::tbb PRIVATE embree OpenEXR::OpenEXR PNG::PNG assimp::assimp draco::draco ${SHADE_STB_LIBRARY})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

shade_add_library(shade)
add_library(shade::shade ALIAS shade)
set_target_properties(shade PROPERTIES EXPORT_NAME shade)

add_executable(shade_cli app/main.cpp app/cli.cpp app/render_film.cpp app/cmd_render.cpp app/cmd_info.cpp
                         app/cmd_compare.cpp app/cmd_grid.cpp app/cmd_plot.cpp app/cmd_bench.cpp app/sheet.cpp app/plot.cpp)
set_target_properties(shade_cli PROPERTIES OUTPUT_NAME shade)
target_compile_options(shade_cli PRIVATE ${SHADE_WARNINGS})
target_include_directories(shade_cli PRIVATE ${SHADE_STB_INCLUDE_DIR})
target_link_libraries(shade_cli PRIVATE shade::shade CLI11::CLI11 ${SHADE_STB_LIBRARY})
# The processes of a job: MPI in the app layer only; the library's renderers know nothing of it.
if(SHADE_MPI)
  target_sources(shade_cli PRIVATE app/distributed_mpi.cpp)
  target_link_libraries(shade_cli PRIVATE MPI::MPI_CXX)
else()
  target_sources(shade_cli PRIVATE app/distributed_single.cpp)
endif()

# The interactive viewer (`shade view`), only where GLFW, OpenGL and Dear ImGui are installed.
add_subdirectory(viewer)

# ---- install: headers, library, CLI and a CMake package config ---------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS shade EXPORT shadeTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS shade_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/shade DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/shade/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shade)
install(EXPORT shadeTargets NAMESPACE shade:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shade)
configure_package_config_file(cmake/shade-config.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/shade-config.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shade)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/shade-config-version.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/shade-config.cmake ${CMAKE_CURRENT_BINARY_DIR}/shade-config-version.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shade)

if(SHADE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SHADE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
