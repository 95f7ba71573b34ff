# ofbtune::core — simulation, scenarios, gains, the certificate model. No solver headers.
file(GLOB OFBTUNE_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ofbtune/*.cc)
# Developers working on one part may leave out another's files: -DOFBTUNE_CORE_EXCLUDE_REGEX=...
set(OFBTUNE_CORE_EXCLUDE_REGEX "" CACHE STRING "Regex of core sources to leave out (development only)")
if(OFBTUNE_CORE_EXCLUDE_REGEX)
  list(FILTER OFBTUNE_CORE_SOURCES EXCLUDE REGEX "${OFBTUNE_CORE_EXCLUDE_REGEX}")
endif()
add_library(ofbtune_core STATIC ${OFBTUNE_CORE_SOURCES})
add_library(ofbtune::core ALIAS ofbtune_core)
target_include_directories(ofbtune_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ofbtune_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE tomlplusplus::tomlplusplus SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared)
target_compile_definitions(ofbtune_core PUBLIC OFBTUNE_VERSION="${PROJECT_VERSION}")
ofbtune_set_warnings(ofbtune_core)

# ofbtune::ipopt — the Ipopt adapter (certifier NLP). Ipopt headers stay inside its .cc files.
file(GLOB OFBTUNE_IPOPT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ofbtune/ipopt/*.cc)
if(OFBTUNE_IPOPT_SOURCES)
  add_library(ofbtune_ipopt STATIC ${OFBTUNE_IPOPT_SOURCES})
  add_library(ofbtune::ipopt ALIAS ofbtune_ipopt)
  target_link_libraries(ofbtune_ipopt PUBLIC ofbtune::core PRIVATE PkgConfig::IPOPT)
  ofbtune_set_warnings(ofbtune_ipopt)
endif()

# ofbtune::nlopt — the NLopt adapter (tuner search and the small certificate solves).
file(GLOB OFBTUNE_NLOPT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ofbtune/nlopt/*.cc)
if(OFBTUNE_NLOPT_SOURCES)
  add_library(ofbtune_nlopt STATIC ${OFBTUNE_NLOPT_SOURCES})
  add_library(ofbtune::nlopt ALIAS ofbtune_nlopt)
  target_link_libraries(ofbtune_nlopt PUBLIC ofbtune::core PRIVATE NLopt::nlopt_cxx)
  ofbtune_set_warnings(ofbtune_nlopt)
endif()
