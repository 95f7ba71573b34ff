# A standalone project that uses an installed ofbtune:
#   cmake -S examples/custom_plant -B build-example -DCMAKE_PREFIX_PATH=/path/to/prefix
#   cmake --build build-example && build-example/custom_plant
cmake_minimum_required(VERSION 3.20)
project(ofbtune_custom_plant LANGUAGES CXX)

find_package(ofbtune 0.2 REQUIRED)

add_executable(custom_plant main.cc)
target_compile_features(custom_plant PRIVATE cxx_std_17)
# core: model, scenario, simulation, certificate, tuning problem; ipopt: the certifier;
# nlopt: the tuner. Their own dependencies come with them.
target_link_libraries(custom_plant PRIVATE ofbtune::core ofbtune::ipopt ofbtune::nlopt)
