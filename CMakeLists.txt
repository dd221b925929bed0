cmake_minimum_required(VERSION 3.25)
# C is enabled because PCL's CMake config pulls in VTK, whose MPI target needs MPI::MPI_C.
project(predmap VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PREDMAP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PREDMAP_BUILD_BENCHMARKS "Build predmap_bench (Google Benchmark)" ON)
option(PREDMAP_BUILD_APPS "Build the command-line programs" ON)
option(PREDMAP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PREDMAP_SANITIZE_THREAD "Build with ThreadSanitizer (for the snapshot threading test)" OFF)
option(PREDMAP_BUILD_FUZZERS "Build the libFuzzer targets of test/fuzz (needs clang; scripts/fuzz)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(PredmapCompilerOptions)
include(GNUInstallDirs)  # before any target uses CMAKE_INSTALL_* in its interface

# Debian 12 pitfall: find MPI (C) before PCL, or VTK::mpi fails to configure.
find_package(MPI COMPONENTS C QUIET)
# The library needs common io filters segmentation; the tests and benchmarks compare with
# PCL's own features, search and kdtree.
find_package(PCL 1.13 REQUIRED COMPONENTS common io filters features search kdtree segmentation)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(octomap REQUIRED)

add_subdirectory(src)
if(PREDMAP_BUILD_APPS OR PREDMAP_BUILD_FUZZERS)
  add_subdirectory(apps)  # the fuzzers need only its option parsers
endif()
if(PREDMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()
if(PREDMAP_BUILD_BENCHMARKS AND NOT PREDMAP_SANITIZE)
  add_subdirectory(test/benchmark)
endif()
if(PREDMAP_BUILD_FUZZERS)
  add_subdirectory(test/fuzz)
endif()

# Install: find_package(predmap) + target_link_libraries(app predmap::predmap), or
# find_package(predmap COMPONENTS core) + predmap::core (each layer exports itself, src/).
include(CMakePackageConfigHelpers)
install(DIRECTORY include/predmap DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
configure_package_config_file(cmake/predmapConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/predmapConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/predmap)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/predmapConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/predmapConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/predmapConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/predmap)
