# The commands of `ofbtune` as a library (tests link it into a program with a test plant
# registered), and the program.
file(GLOB OFBTUNE_TUNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM OFBTUNE_TUNER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
add_library(ofbtune_tuner_commands STATIC ${OFBTUNE_TUNER_SOURCES})
target_include_directories(ofbtune_tuner_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ofbtune_tuner_commands PUBLIC ofbtune::core ofbtune::nlopt ofbtune::ipopt ofbtune_cli CLI11::CLI11)
ofbtune_set_warnings(ofbtune_tuner_commands)
add_executable(ofbtune main.cc)
target_link_libraries(ofbtune PRIVATE ofbtune_tuner_commands)
ofbtune_set_warnings(ofbtune)
