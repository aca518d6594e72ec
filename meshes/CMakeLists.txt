# Gmsh meshes of the FE contact cell, read into deal.II.
find_library(GMSH_LIBRARY gmsh REQUIRED)
add_library(sc_meshes STATIC disk_mesh.cc)
target_link_libraries(sc_meshes PUBLIC sc_common sc_dealii ${GMSH_LIBRARY})
