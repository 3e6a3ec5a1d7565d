# SPDX-License-Identifier: MIT
# Unit and physics tests (each prints "N passed, N failed" and exits non-zero on a failure).
foreach(t spatial hydro physics json_check quadrature adaptive trig sweep_store text_io)
  add_executable(test_${t} test_${t}.c)
  target_include_directories(test_${t} PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(test_${t} PRIVATE lighthill_static m)
  add_test(NAME ${t} COMMAND test_${t})
endforeach()

# The 3-D path (docs/3d.md); reads models/eel3d.json.
add_executable(test_3d test_3d.c)
target_include_directories(test_3d PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(test_3d PRIVATE lighthill_static m)
add_test(NAME 3d COMMAND test_3d ${CMAKE_SOURCE_DIR})
add_executable(test_current test_current.c)
target_include_directories(test_current PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(test_current PRIVATE lighthill_static m)
add_test(NAME current COMMAND test_current ${CMAKE_SOURCE_DIR})
add_executable(test_3d_hybrid test_3d_hybrid.c)
target_include_directories(test_3d_hybrid PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(test_3d_hybrid PRIVATE lighthill_static m)
add_test(NAME 3d_hybrid COMMAND test_3d_hybrid ${CMAKE_SOURCE_DIR})
add_executable(test_3d_adaptive test_3d_adaptive.c)
target_include_directories(test_3d_adaptive PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(test_3d_adaptive PRIVATE lighthill_static m)
add_test(NAME 3d_adaptive COMMAND test_3d_adaptive ${CMAKE_SOURCE_DIR})
add_executable(test_3d_cpg test_3d_cpg.c)
target_include_directories(test_3d_cpg PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(test_3d_cpg PRIVATE lighthill_static m)
add_test(NAME 3d_cpg COMMAND test_3d_cpg ${CMAKE_SOURCE_DIR})
add_executable(test_ground test_ground.c)
target_include_directories(test_ground PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(test_ground PRIVATE lighthill_static m)
add_test(NAME ground COMMAND test_ground)

# Models of any length: a 200-module chain loads, swims, batches, takes the 3-D path; no step
# allocates (docs/api.md, Ownership).
add_executable(test_long test_long.c)
target_link_libraries(test_long PRIVATE lighthill_static m)
add_test(NAME long COMMAND test_long)

# The command line: options, errors, exit codes, atomic outputs, JSON.
add_test(NAME cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:lighthill_cli>)


# Cross-checks of lh_accel: a non-recursive (composite mass matrix) formulation, and MuJoCo for the
# rigid part (only where MuJoCo's C library and header are installed, e.g. Debian libmujoco-dev).
add_executable(test_crba test_crba.c)
target_include_directories(test_crba PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(test_crba PRIVATE lighthill_static m)
add_test(NAME crba COMMAND test_crba)
find_path(LH_MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(LH_MUJOCO_LIBRARY mujoco)
if(LH_MUJOCO_INCLUDE_DIR AND LH_MUJOCO_LIBRARY)
  add_executable(test_mujoco test_mujoco.c)
  target_include_directories(test_mujoco PRIVATE ${LH_MUJOCO_INCLUDE_DIR} ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(test_mujoco PRIVATE lighthill_static ${LH_MUJOCO_LIBRARY} m)
  add_test(NAME mujoco COMMAND test_mujoco)
  add_executable(test_mujoco3d test_mujoco3d.c)
  target_include_directories(test_mujoco3d PRIVATE ${LH_MUJOCO_INCLUDE_DIR})
  target_link_libraries(test_mujoco3d PRIVATE lighthill_static ${LH_MUJOCO_LIBRARY} m)
  add_test(NAME mujoco3d COMMAND test_mujoco3d)
  # MuJoCo's side of bench/swimmer_vs_mujoco.py (docs/envs.md): a program, not a test; the test
  # runs it once briefly (the swimmer swims, nothing diverges)
  add_executable(bench_mujoco_swimmer ${CMAKE_SOURCE_DIR}/bench/mujoco_swimmer.c)
  target_include_directories(bench_mujoco_swimmer PRIVATE ${LH_MUJOCO_INCLUDE_DIR})
  target_link_libraries(bench_mujoco_swimmer PRIVATE ${LH_MUJOCO_LIBRARY} m)
  set_target_properties(bench_mujoco_swimmer PROPERTIES RUNTIME_OUTPUT_DIRECTORY
    ${CMAKE_BINARY_DIR})
  add_test(NAME bench_mujoco_swimmer COMMAND bench_mujoco_swimmer
    ${CMAKE_SOURCE_DIR}/bench/mujoco_swimmer3.xml --duration 5 --repeat 1)
  set_tests_properties(bench_mujoco_swimmer PROPERTIES
    PASS_REGULAR_EXPRESSION "\"mujoco\": \"2[.].*\"steps\": 500,")
elseif(LH_REQUIRE_MUJOCO)
  message(FATAL_ERROR "MuJoCo (Debian libmujoco-dev) not found: it is the independent check of the "
    "rigid-body dynamics. Install it, or configure with -DLH_REQUIRE_MUJOCO=OFF to skip that test.")
else()
  message(STATUS "MuJoCo not found: test_mujoco is not built (LH_REQUIRE_MUJOCO=OFF)")
endif()

# ---- model files: loader, writer, shipped models, `lighthill model` ----
add_executable(test_model_io test_model_io.c ${CMAKE_SOURCE_DIR}/app/cmd_model.c
  ${CMAKE_SOURCE_DIR}/app/cli.c ${CMAKE_SOURCE_DIR}/app/cli_files.c ${CMAKE_SOURCE_DIR}/app/cli_out.c)
target_include_directories(test_model_io PRIVATE ${CMAKE_SOURCE_DIR}/app)
target_compile_definitions(test_model_io PRIVATE LH_MODEL_DIR_REL="${LH_MODEL_DIR_REL}"
  LH_SOURCE_MODEL_DIR="${CMAKE_SOURCE_DIR}/models")
target_link_libraries(test_model_io PRIVATE lighthill_static)
add_test(NAME model_io COMMAND test_model_io ${CMAKE_SOURCE_DIR})
# the fuzz target's entry point over its seed corpus, built with the normal compiler (no libFuzzer)
add_executable(fuzz_model_corpus fuzz/fuzz_model.c fuzz/fuzz_main.c)
target_link_libraries(fuzz_model_corpus PRIVATE lighthill_static)
add_test(NAME model_fuzz_corpus COMMAND fuzz_model_corpus ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus
  ${CMAKE_CURRENT_SOURCE_DIR}/bad_models ${CMAKE_SOURCE_DIR}/models)
# the same for the sweep CSV row parser (the library's lh_sweep_row_parse) and lighthill accel's
# stdin parser (app/)
add_executable(fuzz_sweep_rows_corpus fuzz/fuzz_sweep_rows.c fuzz/fuzz_main.c)
target_link_libraries(fuzz_sweep_rows_corpus PRIVATE lighthill_static m)
add_test(NAME sweep_rows_fuzz_corpus COMMAND fuzz_sweep_rows_corpus
  ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus_sweep_rows)
add_executable(fuzz_accel_corpus fuzz/fuzz_accel.c fuzz/fuzz_main.c
  ${CMAKE_SOURCE_DIR}/app/accel_input.c)
target_include_directories(fuzz_accel_corpus PRIVATE ${CMAKE_SOURCE_DIR}/app)
target_link_libraries(fuzz_accel_corpus PRIVATE lighthill_static)
add_test(NAME accel_fuzz_corpus COMMAND fuzz_accel_corpus ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus_accel)

# ---- the experiments of paper section 5 (sweep, midlines, lateral, thrust, transient) --
add_executable(test_experiments test_experiments.c)
target_link_libraries(test_experiments PRIVATE lighthill_static m)
add_test(NAME experiments COMMAND test_experiments)
add_test(NAME sweep COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep.sh $<TARGET_FILE:lighthill_cli>)
set_tests_properties(sweep PROPERTIES TIMEOUT 600)

# ---- packaging: install, then build examples/c against the installed tree (pkg-config, CMake) ----
# (not in the sanitizer build: its library needs the ASan runtime loaded first)
if(NOT LH_SANITIZE)
  add_test(NAME install COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(install PROPERTIES TIMEOUT 300)
  # build.sh (the quick start CI runs): one set of compile flags, the apt lock waited for
  add_test(NAME build_sh COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_build_sh.sh ${CMAKE_SOURCE_DIR})
  set_tests_properties(build_sh PROPERTIES TIMEOUT 300)
endif()

# the optimiser (lh_optimize, lighthill optimize) and model values set by their keys
add_executable(test_optimize test_optimize.c)
target_link_libraries(test_optimize PRIVATE lighthill_static m)
add_test(NAME optimize COMMAND test_optimize)
add_executable(test_optimize3d test_optimize3d.c)
target_link_libraries(test_optimize3d PRIVATE lighthill_static m)
add_test(NAME optimize3d COMMAND test_optimize3d ${CMAKE_SOURCE_DIR})
add_test(NAME optimize_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_optimize.sh $<TARGET_FILE:lighthill_cli>)
set_tests_properties(optimize_cli PROPERTIES TIMEOUT 300)
# the calibration (lh_fit, lighthill fit; docs/fit.md)
add_executable(test_fit test_fit.c)
target_link_libraries(test_fit PRIVATE lighthill_static m)
add_test(NAME fit COMMAND test_fit)
add_test(NAME fit_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_fit.sh $<TARGET_FILE:lighthill_cli>)
set_tests_properties(fit fit_cli PROPERTIES TIMEOUT 300)
if(LH_SANITIZE) # fit --plot's renderer imports the package, which cannot load this library
  set_tests_properties(fit_cli PROPERTIES ENVIRONMENT "LH_NO_RENDER=1")
endif()

# the step check (period resolved, stiffest joint resolved) on the command line
add_test(NAME steps COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_steps.sh $<TARGET_FILE:lighthill_cli>)

# ---- the one set of model rules: lh_model_validate, its faults, bounds, and what ships passing --
add_executable(test_validate test_validate.c)
target_link_libraries(test_validate PRIVATE lighthill_static m)
add_test(NAME validate COMMAND test_validate ${CMAKE_SOURCE_DIR})

# ---- hostile input to the command line: devices, races, bad rows, overflow, signals ----
add_test(NAME hostile COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_hostile.sh $<TARGET_FILE:lighthill_cli>)
set_tests_properties(hostile PROPERTIES TIMEOUT 600)

# ---- the Python package (python/lighthill): pytest over tests/python, against this build's
# library and CLI. Needs a python3 that imports numpy and pytest (Debian: python3-numpy,
# python3-pytest); the first of the interpreter CMake finds and /usr/bin/python3 that does.
find_package(Python3 COMPONENTS Interpreter)
set(LH_PYTEST_PYTHON "")
set(_lh_pythons)
if(Python3_Interpreter_FOUND)
  list(APPEND _lh_pythons ${Python3_EXECUTABLE})
endif()
if(EXISTS /usr/bin/python3)
  list(APPEND _lh_pythons /usr/bin/python3)
endif()
foreach(_py IN LISTS _lh_pythons)
  execute_process(COMMAND ${_py} -c "import numpy, pytest" RESULT_VARIABLE _rc
    OUTPUT_QUIET ERROR_QUIET)
  if(_rc EQUAL 0)
    set(LH_PYTEST_PYTHON ${_py})
    break()
  endif()
endforeach()
if(LH_SANITIZE)
  message(STATUS "Python tests: not in the sanitizer build (the library needs the ASan runtime first)")
elseif(LH_PYTEST_PYTHON)
  message(STATUS "Python tests: ${LH_PYTEST_PYTHON} -m pytest tests/python")
  add_test(NAME python COMMAND ${LH_PYTEST_PYTHON} -m pytest -q -p no:cacheprovider
    ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python PROPERTIES TIMEOUT 300 ENVIRONMENT
    "LIGHTHILL_LIBRARY=$<TARGET_FILE:lighthill>;LIGHTHILL_CLI=$<TARGET_FILE:lighthill_cli>;PYTHONPATH=${CMAKE_SOURCE_DIR}/python")
elseif(LH_REQUIRE_PYTHON_TESTS)
  message(FATAL_ERROR "no python3 with numpy and pytest for the Python tests "
    "(apt-get install python3-numpy python3-pytest), or configure with -DLH_REQUIRE_PYTHON_TESTS=OFF")
else()
  message(STATUS "Python tests skipped: no python3 with numpy and pytest "
    "(apt-get install python3-numpy python3-pytest)")
endif()

# batched runs: every lane bitwise the scalar run (all shipped models, CPG, ramp, stops, refusals,
# divergence, exact drag, a sweep on 1 and 2 threads)
add_executable(test_batch test_batch.c)
target_link_libraries(test_batch PRIVATE lighthill_static m)
add_test(NAME batch COMMAND test_batch ${CMAKE_SOURCE_DIR})
# robots stepped in lockstep (lhBatchSim): every robot bitwise lh_step alone, every control mode,
# threads, lanes on and off, divergence frozen per robot, resets, refusals
add_executable(test_batch_step test_batch_step.c)
target_link_libraries(test_batch_step PRIVATE lighthill_static m)
add_test(NAME batch_step COMMAND test_batch_step ${CMAKE_SOURCE_DIR})
add_test(NAME no_fma COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_no_fma.sh $<TARGET_FILE:lighthill>)

# ---- the sweep over MPI ranks (liblighthill_mpi): the same bytes on 1, 2, 3 ranks, kills, resume --
if(LH_HAVE_MPI)
  if(MPIEXEC_EXECUTABLE)
    add_test(NAME mpi COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi.sh $<TARGET_FILE:lighthill_cli>
      ${MPIEXEC_EXECUTABLE})
    set_tests_properties(mpi PROPERTIES TIMEOUT 300)
    # the library call itself: results bitwise lh_sweep's, stop, cancel, bad arguments
    add_executable(test_mpi_api test_mpi_api.c)
    target_link_libraries(test_mpi_api PRIVATE lighthill_mpi)
    foreach(np 1 3)
      add_test(NAME mpi_api_${np} COMMAND ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe
        -np ${np} $<TARGET_FILE:test_mpi_api>)
      # (containers often forbid the cross-process reads of Open MPI's shared-memory single copy)
      set(_env "OMPI_MCA_btl_vader_single_copy_mechanism=none")
      if(LH_SANITIZE)
        list(APPEND _env "ASAN_OPTIONS=detect_leaks=0")
      endif()
      set_tests_properties(mpi_api_${np} PROPERTIES TIMEOUT 120 ENVIRONMENT "${_env}")
    endforeach()
    if(LH_SANITIZE)
      # ASan and UBSan as everywhere, but no leak check: Open MPI leaves its own allocations at
      # exit, from plugins it has unloaded (no stack to suppress them by)
      set_tests_properties(mpi PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
    endif()
  elseif(LH_REQUIRE_MPI)
    message(FATAL_ERROR "MPI found but no mpiexec/mpirun to test it with (Debian: openmpi-bin)")
  else()
    message(STATUS "no mpiexec: the MPI sweep test is not run")
  endif()
endif()
# lighthill optimize over MPI ranks: the files of one process
if(LH_HAVE_MPI AND MPIEXEC_EXECUTABLE AND NLopt_FOUND)
  add_test(NAME optimize_mpi COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_optimize_mpi.sh
    $<TARGET_FILE:lighthill_cli> ${MPIEXEC_EXECUTABLE})
  set_tests_properties(optimize_mpi PROPERTIES TIMEOUT 300)
  if(LH_SANITIZE)
    set_tests_properties(optimize_mpi PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  endif()
endif()

# lighthill fit over MPI ranks: the files of one process
if(LH_HAVE_MPI AND MPIEXEC_EXECUTABLE AND CMINPACK_INCLUDE_DIR AND CMINPACK_LIBRARY)
  add_test(NAME fit_mpi COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_fit_mpi.sh
    $<TARGET_FILE:lighthill_cli> ${MPIEXEC_EXECUTABLE})
  set_tests_properties(fit_mpi PROPERTIES TIMEOUT 300)
  if(LH_SANITIZE)
    set_tests_properties(fit_mpi PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  endif()
endif()

# ---- lighthill view (the page in headless Chromium) and lighthill animate (ffprobe on the MP4
# and GIF): tools found here, passed to the scripts; without them those checks are skipped, unless
# LH_REQUIRE_VIEW_TESTS (./build.sh test) makes their absence a configuration error.
find_program(LH_CHROMIUM NAMES chromium chromium-browser google-chrome)
find_program(LH_FFPROBE ffprobe)
set(_lh_view_py "")
set(_lh_gif 0)
set(_lh_mp4 0)
# the renderer's interpreter (as lighthill animate picks it: /usr/bin/python3, else python3)
if(EXISTS /usr/bin/python3)
  set(_lh_view_py /usr/bin/python3)
elseif(Python3_Interpreter_FOUND)
  set(_lh_view_py ${Python3_EXECUTABLE})
endif()
if(_lh_view_py)
  execute_process(COMMAND ${_lh_view_py} -c "import numpy, matplotlib, PIL" RESULT_VARIABLE _rc
    OUTPUT_QUIET ERROR_QUIET)
  if(_rc EQUAL 0)
    set(_lh_gif 1)
    execute_process(COMMAND ${_lh_view_py} -c
      "import sys, matplotlib.animation as a; sys.exit(0 if a.FFMpegWriter.isAvailable() else 1)"
      RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
    if(_rc EQUAL 0)
      set(_lh_mp4 1)
    endif()
  else()
    execute_process(COMMAND ${_lh_view_py} -c "import PIL" RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
    if(NOT _rc EQUAL 0)
      set(_lh_view_py "")
    endif()
  endif()
endif()
set(_lh_view_missing "")
if(NOT LH_CHROMIUM)
  list(APPEND _lh_view_missing chromium)
endif()
if(NOT LH_FFPROBE)
  list(APPEND _lh_view_missing "ffprobe (ffmpeg)")
endif()
if(NOT _lh_gif)
  list(APPEND _lh_view_missing "python3 with numpy, matplotlib and Pillow (python3-pil)")
endif()
if(NOT _lh_mp4)
  list(APPEND _lh_view_missing "ffmpeg for matplotlib")
endif()
if(_lh_view_missing AND LH_REQUIRE_VIEW_TESTS)
  message(FATAL_ERROR "the view/animate tests need: ${_lh_view_missing} (Debian: apt-get install "
    "chromium ffmpeg python3-matplotlib python3-pil), or configure with -DLH_REQUIRE_VIEW_TESTS=OFF")
elseif(_lh_view_missing)
  message(STATUS "view/animate tests: these checks are skipped, missing ${_lh_view_missing}")
endif()
if(LH_REQUIRE_VIEW_TESTS)
  set(_lh_req 1)
else()
  set(_lh_req 0)
endif()
# the renderer imports the package, which cannot load a sanitizer build's library
set(_lh_anim_req ${_lh_req})
if(LH_SANITIZE)
  set(_lh_gif 0)
  set(_lh_mp4 0)
  set(_lh_anim_req 0)
  message(STATUS "animate test: no renders in the sanitizer build (the library needs the ASan runtime first)")
endif()
if(NOT LH_CHROMIUM)
  set(LH_CHROMIUM "")
endif()
if(NOT LH_FFPROBE)
  set(LH_FFPROBE "")
endif()
add_test(NAME view COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_view.sh $<TARGET_FILE:lighthill_cli>)
# what the CLI writes and reads: '-' as stdout, no output over an input, models by name, JSON
add_test(NAME outputs COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_outputs.sh $<TARGET_FILE:lighthill_cli>)
set_tests_properties(view PROPERTIES TIMEOUT 300 ENVIRONMENT
  "LH_CHROMIUM=${LH_CHROMIUM};LH_PYTHON=${_lh_view_py};LH_REQUIRE_VIEW=${_lh_req}")
add_test(NAME animate COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_animate.sh $<TARGET_FILE:lighthill_cli>)
set_tests_properties(animate PROPERTIES TIMEOUT 300 ENVIRONMENT
  "LH_FFPROBE=${LH_FFPROBE};LH_PYTHON=${_lh_view_py};LH_ANIMATE_GIF=${_lh_gif};LH_ANIMATE_MP4=${_lh_mp4};LH_REQUIRE_VIEW=${_lh_anim_req}")
# The 3-D command line and model keys (docs/3d.md).
add_test(NAME cli3d COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_cli3d.sh $<TARGET_FILE:lighthill_cli> ${CMAKE_SOURCE_DIR})
# Every source file names the licence (LICENSE: MIT) in an SPDX line.
add_test(NAME licence COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_licence.sh ${CMAKE_SOURCE_DIR})

# ---- the spec and the compiled model: set_values by the key table, the writer, the accessors --
add_executable(test_model_spec test_model_spec.c)
target_include_directories(test_model_spec PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(test_model_spec PRIVATE lighthill_static m)
add_test(NAME model_spec COMMAND test_model_spec ${CMAKE_SOURCE_DIR})

add_executable(test_derived test_derived.c)
target_include_directories(test_derived PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(test_derived PRIVATE lighthill_static m)
add_test(NAME derived COMMAND test_derived ${CMAKE_SOURCE_DIR})
add_executable(test_surface test_surface.c)
target_include_directories(test_surface PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(test_surface PRIVATE lighthill_static m)
add_test(NAME surface COMMAND test_surface ${CMAKE_SOURCE_DIR})
