# libFuzzer targets of the three parsers (bench/fuzz builds and runs them):
# clang with -fsanitize=fuzzer,address,undefined; the libraries they use are
# built with the same sanitizers (SOFTCRYSTAL_FUZZ in the top CMakeLists.txt).
foreach(target table curve)
  add_executable(fuzz_${target} fuzz_${target}.cc)
  target_link_libraries(fuzz_${target} PRIVATE sc_fit)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
if(SOFTCRYSTAL_WITH_FEM)
  add_executable(fuzz_scene fuzz_scene.cc ${CMAKE_SOURCE_DIR}/pipeline/scene.cc)
  target_link_libraries(fuzz_scene PRIVATE sc_dem sc_fit sc_common sc_dealii)
  target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
endif()
