add_library(sc_common STATIC files.cc process.cc output_lock.cc curve_rows.cc prm_text.cc load_path.cc ${CMAKE_BINARY_DIR}/version.cc)
add_dependencies(sc_common softcrystal_version)
target_include_directories(sc_common PUBLIC ${CMAKE_SOURCE_DIR})
