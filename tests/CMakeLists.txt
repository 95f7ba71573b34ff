include(Catch)
# One Catch2 executable per test directory (tests/ mirrors lib/ by concept); every *_test.cc in
# the directory belongs to it. ofbtune_add_test(NAME DIR LIBS...)
function(ofbtune_add_test name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cc)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/catch_main.cc ${sources})
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ${ARGN})
  target_compile_definitions(${name} PRIVATE
    OFBTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" OFBTUNE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  ofbtune_set_warnings(${name})
  catch_discover_tests(${name} TEST_PREFIX "${name}: " PROPERTIES TIMEOUT 600)
endfunction()

ofbtune_add_test(core_tests core ofbtune::core)
add_dependencies(core_tests ofbtune)  # the CLI tests run build/bin/ofbtune
if(TARGET ofbtune_ipopt)
  ofbtune_add_test(verify_tests verify ofbtune::core ofbtune::ipopt)
  add_dependencies(verify_tests ofbverify)  # the CLI tests run build/bin/ofbverify
endif()
if(TARGET ofbtune_nlopt AND TARGET ofbtune_ipopt)
  ofbtune_add_test(tune_tests tune ofbtune::core ofbtune::nlopt ofbtune::ipopt)
  add_dependencies(tune_tests ofbtune ofbverify)  # end-to-end: export -> simulate / check
endif()
