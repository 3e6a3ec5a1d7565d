# SPDX-License-Identifier: MIT
# A program built against an installed lighthill (find_package):
#   cmake -S examples/c -B build-example -DCMAKE_PREFIX_PATH=/where/lighthill/is/installed
# (sweep_mpi too when lighthill was built with MPI and MPI is found: the component mpi)
cmake_minimum_required(VERSION 3.18)
project(lighthill_example C)
find_package(lighthill 2 REQUIRED OPTIONAL_COMPONENTS mpi)
# the build tree's programs find liblighthill through the RUNPATH CMake writes; installed ones
# (cmake --install) keep it with this, where lighthill is not in the system's library path
# (docs/api.md, Build, install, link)
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)
add_executable(swim swim.c)
target_link_libraries(swim PRIVATE lighthill::lighthill)
# swim to the beach and crawl out (docs/3d.md, Going ashore): run from the source root
add_executable(go_ashore go_ashore.c)
target_link_libraries(go_ashore PRIVATE lighthill::lighthill m)
if(TARGET lighthill::lighthill_mpi)
  add_executable(sweep_mpi sweep_mpi.c)
  target_link_libraries(sweep_mpi PRIVATE lighthill::lighthill_mpi)
  install(TARGETS sweep_mpi RUNTIME DESTINATION bin)
endif()
install(TARGETS swim go_ashore RUNTIME DESTINATION bin)
