# softcrystal: from materials to granular-crystal behaviour in one staged
# pipeline (FE contact curves -> fitted contact table -> DEM / energy
# minimisation -> FE of the whole crystal).  See README.md and DESIGN.md.
cmake_minimum_required(VERSION 3.18)
project(softcrystal LANGUAGES CXX C)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-Wall -Wextra)

# fit/ and dem/ build and test without deal.II (fast tests); the FE stages,
# the meshes and the command line need it.
option(SOFTCRYSTAL_WITH_FEM "Build the deal.II parts (fem, meshes, pipeline)" ON)

# Sanitized builds (bench/asan-tests, bench/fuzz): AddressSanitizer and
# UndefinedBehaviorSanitizer on every target, and for SOFTCRYSTAL_FUZZ (clang)
# libFuzzer's coverage and the fuzz targets of fuzz/ instead of the tests.
option(SOFTCRYSTAL_SANITIZE "Build everything with -fsanitize=address,undefined" OFF)
option(SOFTCRYSTAL_FUZZ "Build the libFuzzer targets (clang; implies SOFTCRYSTAL_SANITIZE)" OFF)
if(SOFTCRYSTAL_SANITIZE OR SOFTCRYSTAL_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SOFTCRYSTAL_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# The code version is regenerated at every build (cmake/version.cmake).
execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
  -DOUT=${CMAKE_BINARY_DIR}/version.cc -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake)
add_custom_target(softcrystal_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DOUT=${CMAKE_BINARY_DIR}/version.cc -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/version.cc
  COMMENT "code version")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(CGAL REQUIRED)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)

add_subdirectory(common)
add_subdirectory(fit)
add_subdirectory(geometry)
add_subdirectory(dem)
add_subdirectory(bands)
if(SOFTCRYSTAL_WITH_FEM)
  find_package(deal.II 9.4 REQUIRED HINTS /usr/share/cmake/deal.II)
  find_package(CLI11 REQUIRED)
  # One interface target for deal.II (its setup macro uses the plain
  # target_link_libraries signature, which cannot mix with ours).
  add_library(sc_dealii INTERFACE)
  target_link_libraries(sc_dealii INTERFACE ${DEAL_II_LIBRARIES_RELEASE})
  target_include_directories(sc_dealii SYSTEM INTERFACE ${DEAL_II_INCLUDE_DIRS})
  separate_arguments(_dealii_release_flags UNIX_COMMAND "${DEAL_II_CXX_FLAGS_RELEASE}")
  target_compile_options(sc_dealii INTERFACE ${_dealii_release_flags})
  target_link_options(sc_dealii INTERFACE -rdynamic -fuse-ld=gold)
  add_subdirectory(meshes)
  add_subdirectory(fem)
  add_subdirectory(pipeline)
endif()

enable_testing()
if(SOFTCRYSTAL_FUZZ)
  add_subdirectory(fuzz)
else()
  add_subdirectory(tests)
endif()
