# Optional: the MPI block executor (docs/mpi.md). Built when find_package(MPI) found Open MPI
# (cmake/AppfabDependencies.cmake sets APPFAB_MPI); the default build works without it.
if(NOT APPFAB_MPI)
  return()
endif()
appfab_add_library(mpi
  SOURCES mpi_executor.cpp
  PUBLIC_LIBS appfab::core MPI::MPI_CXX)
