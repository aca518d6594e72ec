# The deal.II finite-element solver: material law, contact cell.
add_library(sc_fem STATIC neo_hookean.cc body_boundary.cc deformed_output.cc fe_bodies.cc
  contact_set.cc rotation_gauge.cc contact_cell.cc multi_contact_cell.cc crystal_fe.cc)
target_link_libraries(sc_fem PUBLIC sc_fit sc_geometry sc_meshes sc_dealii)
