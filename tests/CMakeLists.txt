# Unit, verification and regression tests (GoogleTest + CTest).
# The test programs without deal.II (common, fit, dem) build and run in seconds; the FE
# and command-line ones need deal.II and the softcrystal binary.
include(GoogleTest)
set(SOFTCRYSTAL_MPI_TESTS fem_tests contact_tests crystal_tests)

function(softcrystal_test name)
  add_executable(${name} ${ARGN})
  if(name IN_LIST SOFTCRYSTAL_MPI_TESTS)
    # MPI/PETSc code needs MPI initialised before the tests run (not so for
    # tests that start softcrystal under mpirun: MPI does not nest).
    target_sources(${name} PRIVATE unit/mpi_test_main.cc)
    target_link_libraries(${name} PRIVATE GTest::gtest sc_dealii)
  else()
    target_link_libraries(${name} PRIVATE GTest::gtest_main)
  endif()
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    SOFTCRYSTAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    SOFTCRYSTAL_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# softcrystal_test(NAME LIBRARY SOURCES...): one executable per area, linked
# to the library it tests.
# Without deal.II: the shared rules, the law and table, the DEM and minimiser.
softcrystal_test(common_tests unit/test_common.cc)
target_link_libraries(common_tests PRIVATE sc_common)
softcrystal_test(fit_tests unit/test_contact_law.cc unit/test_contact_table.cc
                 unit/test_contact_fit.cc unit/test_material_fit.cc)
target_link_libraries(fit_tests PRIVATE sc_fit)
softcrystal_test(dem_tests unit/test_lattice.cc unit/test_analysis.cc)
target_link_libraries(dem_tests PRIVATE sc_dem)
softcrystal_test(dem_verification_tests unit/test_dem_verification.cc unit/test_minimiser.cc unit/test_periodic.cc
                 unit/test_contact_laws.cc unit/test_disk_compliance.cc unit/test_multi_contact.cc)
target_link_libraries(dem_verification_tests PRIVATE sc_dem)
softcrystal_test(bands_tests unit/test_bands.cc)
target_link_libraries(bands_tests PRIVATE sc_bands)

if(SOFTCRYSTAL_WITH_FEM)
  # The FE building blocks and solvers.
  softcrystal_test(fem_tests unit/test_neo_hookean.cc unit/test_disk_mesh.cc unit/test_node_to_segment.cc
                   unit/test_regularised_coulomb.cc unit/test_fe_parts.cc)
  target_link_libraries(fem_tests PRIVATE sc_fem sc_meshes)
  softcrystal_test(contact_tests unit/test_contact_cell.cc unit/test_contact_pair.cc
                   unit/test_multi_contact_cell.cc)
  target_link_libraries(contact_tests PRIVATE sc_fem sc_dem)
  softcrystal_test(crystal_tests unit/test_crystal_fe.cc)
  target_link_libraries(crystal_tests PRIVATE sc_fem)
  # The stage registry and the keys derived from it (in-process).
  softcrystal_test(stage_keys_tests pipeline/test_stage_keys.cc)
  target_link_libraries(stage_keys_tests PRIVATE sc_commands)
  # The coupling-saturation fit of the table stage (in-process).
  softcrystal_test(coupling_fit_tests pipeline/test_coupling_fit.cc)
  target_link_libraries(coupling_fit_tests PRIVATE sc_commands)
  # Command-line tests: they run the softcrystal binary (also under mpirun).
  foreach(command_test bad_input dem_scenes run contact_command table_command study_command
                       fe_crystal_command bands_command calibrate_command walkthroughs)
    softcrystal_test(${command_test}_tests pipeline/test_${command_test}.cc)
    target_link_libraries(${command_test}_tests PRIVATE sc_dem)
    add_dependencies(${command_test}_tests softcrystal)
  endforeach()
  # The generated parts of README.md and docs/reference.md match the
  # program's own --help and --print-parameters (scripts/docs-reference).
  add_test(NAME DocsReference
    COMMAND ${CMAKE_SOURCE_DIR}/scripts/docs-reference --check --binary $<TARGET_FILE:softcrystal>)
endif()

# The per-stage code hashes in the stage keys (cmake/version.cmake): which
# edits rerun which stage.
add_test(NAME StageCodeVersions
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/stage_code_versions
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/stage_code_versions.cmake)
