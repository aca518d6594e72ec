add_library(sc_fit STATIC contact_table.cc curve.cc contact_fit.cc material_fit.cc)
target_link_libraries(sc_fit PUBLIC sc_common NLopt::nlopt)
