# Lattice dynamics of the crystal's contact network (thesis ch. 6): the
# periodic cell, its Bloch matrix, the Brillouin zone and the band gaps.
add_library(sc_bands STATIC unit_cell.cc brillouin_zone.cc band_structure.cc primitive_cell.cc)
target_link_libraries(sc_bands PUBLIC sc_dem Eigen3::Eigen)
