add_library(sc_common STATIC files.cc)
target_include_directories(sc_common PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(sc_common PRIVATE SOFTCRYSTAL_VERSION="${SOFTCRYSTAL_VERSION}")
