add_library(sc_dem STATIC lattice.cc)
target_link_libraries(sc_dem PUBLIC sc_fit Eigen3::Eigen)
