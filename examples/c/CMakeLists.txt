# A program built against an installed lighthill (find_package):
#   cmake -S examples/c -B build-example -DCMAKE_PREFIX_PATH=/where/lighthill/is/installed
cmake_minimum_required(VERSION 3.18)
project(lighthill_example C)
find_package(lighthill 1 REQUIRED)
add_executable(swim swim.c)
target_link_libraries(swim PRIVATE lighthill::lighthill)
