file(GLOB OFBTUNE_TUNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM OFBTUNE_TUNER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
# The commands, shared by `ofbtune` and (with MPI) `ofbtune-mpi`.
add_library(ofbtune_commands OBJECT ${OFBTUNE_TUNER_SOURCES})
target_link_libraries(ofbtune_commands PUBLIC ofbtune::core ofbtune::nlopt ofbtune::ipopt ofbtune_cli CLI11::CLI11)
ofbtune_set_warnings(ofbtune_commands)
add_executable(ofbtune main.cc)
target_link_libraries(ofbtune PRIVATE ofbtune_commands)
ofbtune_set_warnings(ofbtune)
# `mpirun -n R ofbtune-mpi sweep ...`: its own executable, so that `ofbtune` never links MPI.
if(OFBTUNE_MPI_FOUND)
  add_executable(ofbtune-mpi mpi/main.cc)
  target_include_directories(ofbtune-mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(ofbtune-mpi PRIVATE ofbtune_commands ofbtune::mpi)
  # libmpi first on the link line: Ipopt pulls in MUMPS's sequential MPI stubs (libdmumps_seq and
  # libmumps_common_seq define MPI_Comm_rank, ...), and the first library in the lookup order
  # wins the symbol (with the stubs every rank believes it is rank 0).
  target_link_options(ofbtune-mpi BEFORE PRIVATE "LINKER:--push-state,--no-as-needed" ${MPI_mpi_LIBRARY} "LINKER:--pop-state")
  ofbtune_set_warnings(ofbtune-mpi)
endif()
