# ofbverify: certify Theorem 1's condition (21) over a delay set. The commands are a library
# (tests link it into a program with a test plant registered), main.cc parses the command line.
file(GLOB OFBVERIFY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM OFBVERIFY_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
add_library(ofbverify_commands STATIC ${OFBVERIFY_SOURCES})
target_include_directories(ofbverify_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ofbverify_commands PUBLIC ofbtune::core ofbtune::ipopt ofbtune::nlopt ofbtune_cli CLI11::CLI11)
ofbtune_set_warnings(ofbverify_commands)
add_executable(ofbverify main.cc)
target_link_libraries(ofbverify PRIVATE ofbverify_commands)
ofbtune_set_warnings(ofbverify)
