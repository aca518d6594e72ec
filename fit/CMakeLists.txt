add_library(sc_fit STATIC contact_table.cc)
target_link_libraries(sc_fit PUBLIC sc_common)
