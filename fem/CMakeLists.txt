# The deal.II finite-element solver: material law (so far).
add_library(sc_fem STATIC neo_hookean.cc)
target_link_libraries(sc_fem PUBLIC sc_fit sc_dealii)
