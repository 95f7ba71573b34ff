# ofbverify: certify Theorem 1's condition (21) over a delay set.
file(GLOB OFBVERIFY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(ofbverify ${OFBVERIFY_SOURCES})
target_link_libraries(ofbverify PRIVATE ofbtune::core ofbtune::ipopt ofbtune::nlopt ofbtune_cli CLI11::CLI11)
ofbtune_set_warnings(ofbverify)
