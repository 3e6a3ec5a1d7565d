cmake_minimum_required(VERSION 3.18)
project(lighthill VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O2")

option(LH_WERROR "Treat warnings as errors" ON)
option(LH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LH_REQUIRE_MUJOCO "Fail the configuration when MuJoCo is missing (its cross-check test)" ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -ffp-contract=off)
add_compile_definitions(_POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
if(LH_WERROR)
  add_compile_options(-Werror)
endif()
if(LH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenMP COMPONENTS C)
find_path(CJSON_INCLUDE_DIR cjson/cJSON.h REQUIRED)
find_library(CJSON_LIBRARY cjson REQUIRED)

add_library(lighthill
  src/spatial.c src/model.c src/hydro.c src/dynamics.c src/control.c
  src/integrate.c src/observe.c src/run.c src/io_model.c src/experiments.c
  src/json_check.c)
target_include_directories(lighthill PUBLIC include ${CJSON_INCLUDE_DIR} PRIVATE src)
target_link_libraries(lighthill PUBLIC ${CJSON_LIBRARY} m)

add_executable(lighthill_cli app/lighthill.c app/cli.c app/cmd_swim.c app/cmd_accel.c
  app/cmd_bench.c app/cmd_model.c app/cmd_experiments.c app/accel_input.c app/sweep_rows.c)
set_target_properties(lighthill_cli PROPERTIES OUTPUT_NAME lighthill)
target_link_libraries(lighthill_cli PRIVATE lighthill)
if(OpenMP_C_FOUND)
  target_link_libraries(lighthill_cli PRIVATE OpenMP::OpenMP_C)
endif()


enable_testing()
add_subdirectory(tests)
