file(GLOB OFBTUNE_TUNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(ofbtune ${OFBTUNE_TUNER_SOURCES})
target_link_libraries(ofbtune PRIVATE ofbtune::core ofbtune::nlopt ofbtune::ipopt ofbtune_cli CLI11::CLI11)
ofbtune_set_warnings(ofbtune)
