cmake_minimum_required(VERSION 3.20)
project(ofbtune VERSION 0.2.0 LANGUAGES CXX)
include(GNUInstallDirs)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
option(OFBTUNE_BUILD_TESTS "Build the Catch2 tests" ON)

# --- Dependencies: Debian packages only; scripts/install-deps.sh installs all of them. ---
macro(ofbtune_require found package)
  if(NOT ${found})
    message(FATAL_ERROR "ofbtune: ${package} not found. Run ./scripts/install-deps.sh "
                        "(or: sudo apt-get install ${package}).")
  endif()
endmacro()
find_package(Eigen3 3.4 QUIET NO_MODULE)
ofbtune_require(Eigen3_FOUND libeigen3-dev)
# The C++ config (target NLopt::nlopt_cxx); plain find_package(NLopt) gives the C-only build.
find_package(NLopt QUIET CONFIG NO_DEFAULT_PATH
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx /usr/lib/cmake/nlopt_cxx /usr/local/lib/cmake/nlopt_cxx)
if(NOT TARGET NLopt::nlopt_cxx)
  message(FATAL_ERROR "ofbtune: NLopt C++ (target NLopt::nlopt_cxx) not found. Run ./scripts/install-deps.sh "
                      "(or: sudo apt-get install libnlopt-cxx-dev).")
endif()
find_package(SUNDIALS QUIET CONFIG)
ofbtune_require(SUNDIALS_FOUND libsundials-dev)
find_package(PkgConfig QUIET)
ofbtune_require(PKG_CONFIG_FOUND pkg-config)
pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
ofbtune_require(IPOPT_FOUND coinor-libipopt-dev)
find_package(tomlplusplus QUIET CONFIG)
ofbtune_require(tomlplusplus_FOUND libtomlplusplus-dev)
find_package(nlohmann_json 3 QUIET CONFIG)
ofbtune_require(nlohmann_json_FOUND nlohmann-json3-dev)
find_package(CLI11 QUIET CONFIG)
ofbtune_require(CLI11_FOUND libcli11-dev)
find_package(Threads REQUIRED)

function(ofbtune_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  target_compile_features(${target} PUBLIC cxx_std_17)
endfunction()

add_subdirectory(lib)
add_subdirectory(tuner)
add_subdirectory(verify)
add_subdirectory(bench)

# --- Install: libraries, headers (lib/CMakeLists.txt), executables, scenarios, CMake package,
# pkg-config file. `cmake --install build --prefix P`; README "Install and use as a library". ---
install(TARGETS ofbtune ofbverify RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ofbtune/scenarios)
include(CMakePackageConfigHelpers)
set(OFBTUNE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ofbtune)
install(EXPORT ofbtuneTargets NAMESPACE ofbtune:: DESTINATION ${OFBTUNE_CMAKE_DIR})
configure_package_config_file(cmake/ofbtuneConfig.cmake.in ${CMAKE_BINARY_DIR}/ofbtuneConfig.cmake
  INSTALL_DESTINATION ${OFBTUNE_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/ofbtuneConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/ofbtuneConfig.cmake ${CMAKE_BINARY_DIR}/ofbtuneConfigVersion.cmake
  DESTINATION ${OFBTUNE_CMAKE_DIR})
# pkg-config: the static libraries' private dependencies go on the link line as plain libraries.
set(OFBTUNE_PC_PRIVATE_LIBS "")
foreach(t SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunlinsoldense_shared
          SUNDIALS::sunmatrixdense_shared tomlplusplus::tomlplusplus NLopt::nlopt_cxx)
  get_target_property(location ${t} LOCATION)
  string(APPEND OFBTUNE_PC_PRIVATE_LIBS " ${location}")
endforeach()
list(JOIN IPOPT_LDFLAGS " " ipopt_ldflags)
string(APPEND OFBTUNE_PC_PRIVATE_LIBS " ${ipopt_ldflags}")
string(STRIP "${OFBTUNE_PC_PRIVATE_LIBS}" OFBTUNE_PC_PRIVATE_LIBS)
file(RELATIVE_PATH OFBTUNE_PC_PREFIX_FROM_PCDIR /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" OFBTUNE_PC_PREFIX_FROM_PCDIR "${OFBTUNE_PC_PREFIX_FROM_PCDIR}")
configure_file(cmake/ofbtune.pc.in ${CMAKE_BINARY_DIR}/ofbtune.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/ofbtune.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
if(OFBTUNE_BUILD_TESTS)
  find_package(Catch2 2 QUIET CONFIG)
  ofbtune_require(Catch2_FOUND catch2)
  enable_testing()
  add_subdirectory(tests)
endif()
