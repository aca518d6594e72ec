# The scene reader (deal.II ParameterHandler) and the softcrystal command.
add_library(sc_pipeline STATIC scene.cc stages.cc table_stage.cc figures.cc comparison.cc)
target_compile_definitions(sc_pipeline PRIVATE SOFTCRYSTAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(sc_pipeline PUBLIC sc_dem sc_fit sc_fem sc_dealii)

add_executable(softcrystal main.cc check_command.cc fit_command.cc dem_command.cc
  em_command.cc run_command.cc contact_command.cc table_command.cc
  study_command.cc convergence.cc fe_crystal_command.cc)
target_compile_definitions(softcrystal PRIVATE SOFTCRYSTAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(softcrystal PRIVATE sc_pipeline CLI11::CLI11)
