# The deal.II finite-element solver: material law, contact cell.
add_library(sc_fem STATIC neo_hookean.cc contact_cell.cc)
target_link_libraries(sc_fem PUBLIC sc_fit sc_meshes sc_dealii)
