add_library(sc_dem STATIC particles.cc contact_laws.cc neighbour_list.cc
  forces.cc multi_contact.cc dem_run.cc output.cc analysis.cc minimiser.cc voronoi.cc structure.cc)
find_package(PNG REQUIRED)
target_link_libraries(sc_dem PUBLIC sc_geometry sc_fit Eigen3::Eigen PNG::PNG NLopt::nlopt CGAL::CGAL)
