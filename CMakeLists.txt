# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.18)
project(lighthill VERSION 2.0.0 LANGUAGES C
  DESCRIPTION "Swimming-robot simulator after Porez, Boyer & Ijspeert (Lighthill's elongated-body theory)")

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O2")

# A user who only builds the library needs a C compiler, CMake and libcjson-dev; the tests,
# MuJoCo (their independent check of the rigid-body dynamics) and -Werror are for development and
# CI (./build.sh test turns them all on).
option(LH_WERROR "Treat warnings as errors" OFF)
option(LH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LH_BUILD_TESTS "Build the tests" ON)
option(LH_REQUIRE_MUJOCO "Fail the configuration when MuJoCo is missing (its cross-check test)" OFF)
option(LH_REQUIRE_PYTHON_TESTS "Fail the configuration when the Python tests cannot run" OFF)
option(LH_REQUIRE_VIEW_TESTS
  "Fail the configuration when the view/animate tests lack chromium, ffmpeg, matplotlib or Pillow" OFF)
option(LH_REQUIRE_NLOPT "Fail the configuration when NLopt is missing (lighthill optimize)" OFF)
option(LH_REQUIRE_CMINPACK "Fail the configuration when cminpack is missing (lighthill fit)" OFF)
option(LH_INSTALL_PYTHON "Install the Python package for the system python3" ON)
# MPI (docs/mpi.md): the optional liblighthill_mpi (lh_sweep_mpi, include/lighthill/mpi.h) and
# `mpirun lighthill sweep`; the core library never depends on MPI.
set(LH_MPI AUTO CACHE STRING "Build liblighthill_mpi and the CLI's MPI sweep: AUTO (when MPI is found), ON (required), OFF")
set_property(CACHE LH_MPI PROPERTY STRINGS AUTO ON OFF)
option(LH_REQUIRE_MPI "Fail the configuration when MPI is missing (the MPI sweep and its tests)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -ffp-contract=off)
# GCC's note that the ABI for passing 32-byte vectors changed in GCC 4.6 (src/dynamics/simd.h's
# static inline helpers take them by value; none is an exported function, so the note does not apply)
include(CheckCCompilerFlag)
check_c_compiler_flag(-Wpsabi LH_HAVE_WPSABI)
if(LH_HAVE_WPSABI)
  add_compile_options(-Wno-psabi)
endif()
add_compile_definitions(_POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
if(LH_WERROR)
  add_compile_options(-Werror)
endif()
if(LH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
find_package(OpenMP COMPONENTS C)
set(LH_HAVE_MPI OFF)
if(NOT LH_MPI MATCHES "^(AUTO|ON|OFF)$")
  message(FATAL_ERROR "LH_MPI must be AUTO, ON or OFF, not '${LH_MPI}'")
endif()
if(LH_MPI STREQUAL "OFF" AND LH_REQUIRE_MPI)
  message(FATAL_ERROR "LH_REQUIRE_MPI=ON contradicts LH_MPI=OFF")
endif()
if(NOT LH_MPI STREQUAL "OFF")
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    set(LH_HAVE_MPI ON)
    message(STATUS "MPI ${MPI_C_VERSION} found: building liblighthill_mpi")
  elseif(LH_MPI STREQUAL "ON" OR LH_REQUIRE_MPI)
    message(FATAL_ERROR "MPI not found (Debian: libopenmpi-dev openmpi-bin): it builds the MPI "
      "sweep and its tests. Install it, or configure with -DLH_MPI=AUTO -DLH_REQUIRE_MPI=OFF.")
  else()
    message(STATUS "MPI not found: liblighthill_mpi and the MPI sweep are not built (LH_MPI=AUTO)")
  endif()
endif()
find_path(CJSON_INCLUDE_DIR cjson/cJSON.h REQUIRED)
find_library(CJSON_LIBRARY cjson REQUIRED)
# NLopt (Debian libnlopt-dev): the optimiser of lh_optimize / lighthill optimize; optional
find_package(NLopt CONFIG QUIET)
if(NLopt_FOUND)
  message(STATUS "NLopt ${NLopt_VERSION}: lh_optimize and lighthill optimize are built")
  set(LH_PC_NLOPT " -lnlopt")
elseif(LH_REQUIRE_NLOPT)
  message(FATAL_ERROR "NLopt (Debian libnlopt-dev) is needed for lighthill optimize. Install it, "
    "or configure with -DLH_REQUIRE_NLOPT=OFF to build without the optimiser.")
else()
  message(STATUS "NLopt not found: lh_optimize reports that it is not available")
  set(LH_PC_NLOPT "")
endif()

# cminpack (Debian libcminpack-dev, BSD): MINPACK's Levenberg-Marquardt of lh_fit / lighthill fit
find_path(CMINPACK_INCLUDE_DIR cminpack.h PATH_SUFFIXES cminpack-1 cminpack)
find_library(CMINPACK_LIBRARY cminpack)
if(CMINPACK_INCLUDE_DIR AND CMINPACK_LIBRARY)
  message(STATUS "cminpack: lh_fit and lighthill fit are built (${CMINPACK_LIBRARY})")
  set(LH_PC_NLOPT "${LH_PC_NLOPT} -lcminpack")
elseif(LH_REQUIRE_CMINPACK)
  message(FATAL_ERROR "cminpack (Debian libcminpack-dev) is needed for lighthill fit. Install it, "
    "or configure with -DLH_REQUIRE_CMINPACK=OFF to build without the calibration.")
else()
  message(STATUS "cminpack not found: lh_fit reports that it is not available")
endif()

# the version header, generated from project(VERSION) so that the two never disagree
configure_file(include/lighthill/version.h.in ${CMAKE_BINARY_DIR}/include/lighthill/version.h @ONLY)

# The library's objects, compiled once (position independent, hidden symbols: the public headers
# export what they declare), then linked as the shared library users get and as a static library
# the tests use to reach internal functions.
set(LH_SOURCES src/api.c
  src/model/model.c src/model/model3d.c src/model/validate.c
  src/io/model_keys.c src/io/model_parse.c src/io/model_read.c src/io/model_write.c
  src/io/model_set.c src/io/json_check.c src/io/files.c src/io/sweep_rows.c src/io/sweep_store.c
  src/io/recording.c
  src/dynamics/control.c src/dynamics/dynamics.c src/dynamics/dynamics3d.c src/dynamics/hydro.c
  src/dynamics/simd.c src/dynamics/spatial.c src/dynamics/current.c
  src/dynamics/surface.c
  src/dynamics/ground.c
  src/run/data.c src/run/integrate.c src/run/observe.c src/run/observe3d.c src/run/record.c
  src/run/run.c
  src/experiments/experiments.c src/experiments/optimize.c src/experiments/fit.c
  src/experiments/fit_solve.c src/experiments/fit_stats.c
  src/parallel/batch.c src/parallel/batch_step.c)
add_library(lighthill_objects OBJECT ${LH_SOURCES})
# the batched kernel: -O3 so that GCC vectorises its lanes (no reassociation: results unchanged)
set_source_files_properties(src/parallel/batch.c PROPERTIES COMPILE_OPTIONS "-O3")
# the scalar pipeline too (-O3 only lets GCC keep values in registers and pair independent
# operations; the operations and their order are the source's: results unchanged)
set_source_files_properties(src/dynamics/dynamics.c src/dynamics/hydro.c src/dynamics/control.c
  src/dynamics/simd.c src/dynamics/dynamics3d.c src/dynamics/spatial.c src/dynamics/current.c
  src/run/integrate.c
  src/run/observe.c src/run/observe3d.c PROPERTIES COMPILE_OPTIONS "-O3")
# (the planar recursion: GCC's pairing of its scalar operations into 2-wide vectors costs more
# shuffles than it saves)
set_source_files_properties(src/dynamics/dynamics.c PROPERTIES COMPILE_OPTIONS "-O3;-fno-tree-slp-vectorize")
set_target_properties(lighthill_objects PROPERTIES POSITION_INDEPENDENT_CODE ON
  C_VISIBILITY_PRESET hidden)
target_include_directories(lighthill_objects
  PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/include>
         ${CJSON_INCLUDE_DIR}
  PRIVATE src)
if(OpenMP_C_FOUND)
  target_link_libraries(lighthill_objects PUBLIC OpenMP::OpenMP_C)
endif()
if(NLopt_FOUND)
  set_source_files_properties(src/experiments/optimize.c PROPERTIES COMPILE_DEFINITIONS LH_HAVE_NLOPT)
  target_include_directories(lighthill_objects PRIVATE
    $<TARGET_PROPERTY:NLopt::nlopt,INTERFACE_INCLUDE_DIRECTORIES>)
endif()

if(CMINPACK_INCLUDE_DIR AND CMINPACK_LIBRARY)
  set_source_files_properties(src/experiments/fit.c src/experiments/fit_solve.c
    src/experiments/fit_stats.c PROPERTIES COMPILE_DEFINITIONS LH_HAVE_CMINPACK)
  target_include_directories(lighthill_objects PRIVATE ${CMINPACK_INCLUDE_DIR})
endif()

add_library(lighthill SHARED $<TARGET_OBJECTS:lighthill_objects>)
add_library(lighthill::lighthill ALIAS lighthill)
set_target_properties(lighthill PROPERTIES VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR} C_VISIBILITY_PRESET hidden)
target_include_directories(lighthill PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lighthill PRIVATE ${CJSON_LIBRARY} m)
if(NLopt_FOUND)
  target_link_libraries(lighthill PRIVATE NLopt::nlopt)
endif()
if(OpenMP_C_FOUND)
  target_link_libraries(lighthill PRIVATE OpenMP::OpenMP_C)
endif()
if(CMINPACK_INCLUDE_DIR AND CMINPACK_LIBRARY)
  target_link_libraries(lighthill PRIVATE ${CMINPACK_LIBRARY})
endif()

add_library(lighthill_static STATIC $<TARGET_OBJECTS:lighthill_objects>)
target_include_directories(lighthill_static PUBLIC include ${CMAKE_BINARY_DIR}/include
  ${CJSON_INCLUDE_DIR} PRIVATE src)
target_link_libraries(lighthill_static PUBLIC ${CJSON_LIBRARY} m)
if(NLopt_FOUND)
  target_link_libraries(lighthill_static PUBLIC NLopt::nlopt)
endif()
if(OpenMP_C_FOUND)
  target_link_libraries(lighthill_static PUBLIC OpenMP::OpenMP_C)
endif()
if(CMINPACK_INCLUDE_DIR AND CMINPACK_LIBRARY)
  target_link_libraries(lighthill_static PUBLIC ${CMINPACK_LIBRARY})
endif()

# the MPI sweep: a library of its own over liblighthill's public API, so that only those who want
# MPI link it
if(LH_HAVE_MPI)
  add_library(lighthill_mpi SHARED src/parallel/mpi.c src/parallel/mpi_sweep.c
    src/parallel/mpi_search.c)
  add_library(lighthill::lighthill_mpi ALIAS lighthill_mpi)
  set_target_properties(lighthill_mpi PROPERTIES VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR} C_VISIBILITY_PRESET hidden
    INSTALL_RPATH "$ORIGIN")
  target_include_directories(lighthill_mpi PRIVATE src)
  target_link_libraries(lighthill_mpi PUBLIC lighthill MPI::MPI_C)
  if(OpenMP_C_FOUND)
    target_link_libraries(lighthill_mpi PRIVATE OpenMP::OpenMP_C)
  endif()
endif()

# the viewer's page (lighthill view): app/viewer.html, kept as a real HTML file, embedded as bytes
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/viewer_html.c
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_SOURCE_DIR}/app/viewer.html
    -DOUT=${CMAKE_BINARY_DIR}/viewer_html.c -DNAME=lh_viewer_html -P ${CMAKE_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${CMAKE_SOURCE_DIR}/app/viewer.html ${CMAKE_SOURCE_DIR}/cmake/embed.cmake
  COMMENT "Embedding app/viewer.html")
add_executable(lighthill_cli app/lighthill.c app/cli.c app/cli_files.c app/cli_out.c app/cli_param.c app/cmd_swim.c app/cmd_accel.c
  app/cmd_bench.c app/cmd_model.c app/cmd_sweep.c app/sweep_lists.c app/exp_common.c
  app/cmd_midlines.c app/cmd_lateral.c app/cmd_thrust.c app/cmd_transient.c app/cmd_optimize.c app/accel_input.c
  app/cmd_view.c app/cmd_fit.c ${CMAKE_BINARY_DIR}/viewer_html.c)
# the installed CLI finds the installed library through its RUNPATH, relative to itself (so that
# `cmake --install --prefix DIR` works whatever prefix was configured; docs/api.md)
file(RELATIVE_PATH LH_BIN_TO_LIB ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
set_target_properties(lighthill_cli PROPERTIES OUTPUT_NAME lighthill
  INSTALL_RPATH "$ORIGIN/${LH_BIN_TO_LIB}")
target_include_directories(lighthill_cli PRIVATE ${CJSON_INCLUDE_DIR})
target_link_libraries(lighthill_cli PRIVATE lighthill ${CJSON_LIBRARY} m ${CMAKE_DL_LIBS})
# where lighthill bench looks for MuJoCo's matched model: the source tree, then the installed copy
target_compile_definitions(lighthill_cli PRIVATE
  LH_BENCH_DIRS="${CMAKE_SOURCE_DIR}/bench:${CMAKE_INSTALL_FULL_DATADIR}/lighthill/bench")
if(OpenMP_C_FOUND)
  target_link_libraries(lighthill_cli PRIVATE OpenMP::OpenMP_C)
endif()
if(LH_HAVE_MPI)
  target_link_libraries(lighthill_cli PRIVATE lighthill_mpi)
  target_compile_definitions(lighthill_cli PRIVATE LH_HAVE_MPI=1)
endif()

# ---- install: library, headers, CLI, models, docs, pkg-config, CMake package, Python ----------
include(CMakePackageConfigHelpers)
# relocatable: the prefix is found from where the .pc file lies (${pcfiledir}), so that
# `cmake --install --prefix DIR` works whatever prefix was configured
string(REGEX REPLACE "[^/]+" ".." LH_PC_UP "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
install(TARGETS lighthill EXPORT lighthillTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# the static library too, as liblighthill.a (for `pkg-config --static`: lighthill.pc's
# Libs.private lists what it needs; the build tree keeps the name liblighthill_static.a)
install(FILES $<TARGET_FILE:lighthill_static> DESTINATION ${CMAKE_INSTALL_LIBDIR} RENAME liblighthill.a)
install(TARGETS lighthill_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(LH_HAVE_MPI)
  install(DIRECTORY include/lighthill DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
  install(TARGETS lighthill_mpi EXPORT lighthillMpiTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT lighthillMpiTargets NAMESPACE lighthill::
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lighthill)
  # lighthill-mpi.pc: the MPI flags CMake found (absolute: they belong to the system's MPI)
  set(LH_PC_MPI_CFLAGS "")
  foreach(_d IN LISTS MPI_C_INCLUDE_DIRS)
    string(APPEND LH_PC_MPI_CFLAGS " -I${_d}")
  endforeach()
  set(LH_PC_MPI_LIBS "")
  foreach(_l IN LISTS MPI_C_LIBRARIES)
    string(APPEND LH_PC_MPI_LIBS " ${_l}")
  endforeach()
  configure_file(cmake/lighthill-mpi.pc.in ${CMAKE_BINARY_DIR}/lighthill-mpi.pc @ONLY)
  install(FILES ${CMAKE_BINARY_DIR}/lighthill-mpi.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
else()
  install(DIRECTORY include/lighthill DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h"
    PATTERN "mpi.h" EXCLUDE)
endif()
install(FILES ${CMAKE_BINARY_DIR}/include/lighthill/version.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lighthill)
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lighthill/models)
install(DIRECTORY bench/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lighthill/bench)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)
install(EXPORT lighthillTargets NAMESPACE lighthill::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lighthill)
configure_package_config_file(cmake/lighthillConfig.cmake.in
  ${CMAKE_BINARY_DIR}/lighthillConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lighthill)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/lighthillConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/lighthillConfig.cmake ${CMAKE_BINARY_DIR}/lighthillConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lighthill)
# Libs.private: what liblighthill.a needs (cJSON, libm, NLopt, cminpack and OpenMP's runtime
# where used)
set(LH_PC_PRIVATE " -lcjson -lm${LH_PC_NLOPT}")
if(OpenMP_C_FOUND)
  foreach(_l IN LISTS OpenMP_C_LIB_NAMES)
    string(APPEND LH_PC_PRIVATE " -l${_l}")
  endforeach()
endif()
configure_file(cmake/lighthill.pc.in ${CMAKE_BINARY_DIR}/lighthill.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/lighthill.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
if(LH_INSTALL_PYTHON AND EXISTS ${CMAKE_SOURCE_DIR}/python/lighthill)
  # the package for the system python3 (Debian's dist-packages), finding the library installed
  # beside it through the path written into _install.py
  # (Debian: /usr/lib/python3/dist-packages for the prefix /usr, else
  # <prefix>/lib/python3.N/dist-packages, both on the system python3's sys.path for /usr/local)
  set(_lh_sys_python python3)
  if(EXISTS /usr/bin/python3)
    set(_lh_sys_python /usr/bin/python3)
  endif()
  execute_process(COMMAND ${_lh_sys_python} -c "import sys; print('%d.%d' % sys.version_info[:2])"
    OUTPUT_VARIABLE _lh_pyver OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr" OR NOT _lh_pyver)
    set(_lh_pydir "lib/python3/dist-packages")
  else()
    set(_lh_pydir "lib/python${_lh_pyver}/dist-packages")
  endif()
  set(LH_PYTHON_DIR "${_lh_pydir}" CACHE STRING "where the Python package is installed (relative to the prefix)")
  install(DIRECTORY python/lighthill DESTINATION ${LH_PYTHON_DIR} PATTERN "__pycache__" EXCLUDE)
  install(CODE "file(WRITE \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${LH_PYTHON_DIR}/lighthill/_install.py\"
    \"LIBRARY = '\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/liblighthill.so.${PROJECT_VERSION_MAJOR}'\\n\")")
endif()

# where lighthill animate finds the renderer (python/lighthill/animate.py): installed beside the
# CLI (<bindir>/../LH_PYTHON_DIR), else in the source tree
if(NOT LH_PYTHON_DIR)
  set(LH_PYTHON_DIR "lib/python3/dist-packages")
endif()
target_compile_definitions(lighthill_cli PRIVATE LH_PYTHON_DIR="${LH_PYTHON_DIR}"
  LH_SOURCE_PYTHON_DIR="${CMAKE_SOURCE_DIR}/python")

# where --model NAME finds the shipped models: the installed <datadir>/lighthill/models, given
# relative to <bindir> (a moved prefix still works), else the source tree's models/
file(RELATIVE_PATH LH_MODEL_DIR_REL "${CMAKE_INSTALL_FULL_BINDIR}"
  "${CMAKE_INSTALL_FULL_DATADIR}/lighthill/models")
target_compile_definitions(lighthill_cli PRIVATE LH_MODEL_DIR_REL="${LH_MODEL_DIR_REL}"
  LH_SOURCE_MODEL_DIR="${CMAKE_SOURCE_DIR}/models")

if(LH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
