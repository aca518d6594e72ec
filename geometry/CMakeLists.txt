# The crystal's geometry, neutral between the DEM (dem/) and the FE (fem/):
# the lattice builder and the domain (walls, periods, minimum image).
add_library(sc_geometry STATIC crystal.cc domain.cc)
target_link_libraries(sc_geometry PUBLIC sc_fit sc_common)
