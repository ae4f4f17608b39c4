cmake_minimum_required(VERSION 3.18)
project(grains VERSION 0.1.0 LANGUAGES C)

# ---- options --------------------------------------------------------------
option(GRAINS_WERROR "Treat warnings as errors" ON)
option(GRAINS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRAINS_MPI "Build the MPI sweep runner when Open MPI is found" ON)
option(GRAINS_FUZZ "Build the libFuzzer targets of fuzz/ (needs CMAKE_C_COMPILER=clang; docs/fuzzing.md)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
# Release builds count overlaps and report them; debug and sanitizer builds also
# assert that there are none (assert() is live without NDEBUG).
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O2 -g -DNDEBUG")

add_compile_options(-Wall -Wextra)
# sqrt() as one instruction (no errno): the results are the same IEEE values.
add_compile_options(-fno-math-errno)
if(GRAINS_WERROR)
  add_compile_options(-Werror)
endif()
add_compile_definitions(_POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
if(GRAINS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all -UNDEBUG)
  add_link_options(-fsanitize=address,undefined)
endif()
# Fuzzing: everything instrumented for coverage and checked by ASan + UBSan, built as
# released (NDEBUG: the engine counts overlaps instead of asserting, as users run it);
# only the fuzz_* targets link libFuzzer's main.
if(GRAINS_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GRAINS_FUZZ needs clang (libFuzzer): cmake -DCMAKE_C_COMPILER=clang -DGRAINS_FUZZ=ON ...")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- dependencies (Debian packages; scripts/install-deps.sh) --------------
find_package(PkgConfig REQUIRED)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
find_library(MATH_LIBRARY m REQUIRED)

# ---- version --------------------------------------------------------------
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE GRAINS_GIT_REVISION
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT GRAINS_GIT_REVISION)
  set(GRAINS_GIT_REVISION "unknown")
endif()

# ---- the libraries -----------------------------------------------------------
# One folder per layer. Two static libraries:
#   grains_core  core (kinematics, rng, config, output, run folders), formats (GSD,
#                H5MD), engine (state, cells, calendar, event loop), drivers,
#                observers, model, analysis:
#                everything a simulation or an analysis needs; no MPI.
#   grains_app   run (a whole simulation run with its outputs), sweep, reproduce,
#                render (drawing snapshots, grains movie): what the commands call;
#                links MPI when found, and cairo.
# Position-independent code, so that a shared library can be built on top of them.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
file(GLOB GRAINS_CORE_SOURCES CONFIGURE_DEPENDS
  src/core/*.c src/formats/*.c src/engine/*.c src/drivers/*.c src/observers/*.c src/model/*.c src/analysis/*.c)
add_library(grains_core STATIC ${GRAINS_CORE_SOURCES})
set_target_properties(grains_core PROPERTIES OUTPUT_NAME grains_core)
target_include_directories(grains_core PUBLIC ${CMAKE_SOURCE_DIR}/include ${RANDOM123_INCLUDE_DIR})
target_compile_definitions(grains_core PRIVATE
  GRAINS_VERSION_STRING="${PROJECT_VERSION}" GRAINS_GIT_REVISION="${GRAINS_GIT_REVISION}")
target_link_libraries(grains_core PUBLIC PkgConfig::GSL PkgConfig::HDF5 PkgConfig::CJSON PkgConfig::ZLIB ${MATH_LIBRARY})

file(GLOB GRAINS_APP_SOURCES CONFIGURE_DEPENDS src/run/*.c src/sweep/*.c src/reproduce/*.c src/render/*.c)
add_library(grains_app STATIC ${GRAINS_APP_SOURCES})
set_target_properties(grains_app PROPERTIES OUTPUT_NAME grains_app)
target_link_libraries(grains_app PUBLIC grains_core)

# ---- cairo: drawing snapshots (src/render/: grains movie, the report's snapshot figure) ----
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
target_link_libraries(grains_app PUBLIC PkgConfig::CAIRO)

# ---- MPI (optional): `mpirun grains sweep` hands runs out to the ranks -------
# Without Open MPI the sweep runner still has its local process pool.
if(GRAINS_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    target_link_libraries(grains_app PUBLIC MPI::MPI_C)
    target_compile_definitions(grains_app PRIVATE GRAINS_HAVE_MPI=1)
  else()
    message(STATUS "MPI not found: grains sweep runs locally only")
  endif()
endif()

# The smallest library a program of ours needs: grains_app if its source uses the run,
# sweep, reproduce or render layers (their headers, reproduce's private one, or the test
# helper that runs the engine), else grains_core.
function(grains_library_for src out)
  file(READ ${src} text)
  if(text MATCHES "grains/(run|sweep|reproduce|render|movie)\\.h|reproduce_internal\\.h|ts_run_engine")
    set(${out} grains_app PARENT_SCOPE)
  else()
    set(${out} grains_core PARENT_SCOPE)
  endif()
endfunction()

# ---- the command-line tool: build/grains ----------------------------------
file(GLOB GRAINS_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.c)
add_executable(grains ${GRAINS_CLI_SOURCES})
target_link_libraries(grains PRIVATE grains_app)

# ---- tests ----------------------------------------------------------------
# tests/unit/*.c: the default suite (ctest -L unit), minutes on 2 cores.
# tests/validation/*.c: long physics validation (ctest -L validation, or
# `cmake --build build --target validate`).
enable_testing()
# Under the sanitizers, memory that HDF5 1.10 itself loses on its error paths (a
# damaged checkpoint or data.h5, as the fault tests feed it) is not ours to report.
set(GRAINS_TEST_ENV "CMOCKA_MESSAGE_OUTPUT=stdout")
if(GRAINS_SANITIZE)
  list(APPEND GRAINS_TEST_ENV "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/fuzz/lsan.supp:print_suppressions=0")
endif()
function(grains_add_tests folder label timeout)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${folder}/test_*.c)
  foreach(src ${test_sources})
    get_filename_component(name ${src} NAME_WE)
    grains_library_for(${src} lib)
    set(support ${CMAKE_SOURCE_DIR}/tests/support/test_support.c ${CMAKE_SOURCE_DIR}/tests/support/reference.c)
    if(lib STREQUAL "grains_app")
      list(APPEND support ${CMAKE_SOURCE_DIR}/tests/support/test_support_run.c)
    endif()
    add_executable(${name} ${src} ${support})
    target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
    target_link_libraries(${name} PRIVATE ${lib} PkgConfig::CMOCKA)
    target_compile_definitions(${name} PRIVATE GRAINS_CLI="$<TARGET_FILE:grains>"
      GRAINS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    add_dependencies(${name} grains)
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES LABELS ${label} TIMEOUT ${timeout}
      ENVIRONMENT "${GRAINS_TEST_ENV}")
  endforeach()
endfunction()
grains_add_tests(unit unit 600)
grains_add_tests(validation validation 7200)
add_custom_target(validate COMMAND ${CMAKE_CTEST_COMMAND} -L validation --output-on-failure
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR} USES_TERMINAL)

# ---- benchmarks (bench/, never part of the tests) -------------------------
file(GLOB GRAINS_BENCH_SOURCES CONFIGURE_DEPENDS bench/bench_*.c)
foreach(src ${GRAINS_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  grains_library_for(${src} lib)
  target_link_libraries(${name} PRIVATE ${lib})
  add_dependencies(test_option_parsing ${name})   # it runs every bench program's argument checks
endforeach()
# the workload bench's event counts against those recorded from main 4d31e32 (the same
# trajectories: tests/check_bench_events.sh)
add_test(NAME test_bench_events COMMAND ${CMAKE_SOURCE_DIR}/tests/check_bench_events.sh
  $<TARGET_FILE:bench_workload> ${CMAKE_SOURCE_DIR}/tests/bench_events.expected)
set_tests_properties(test_bench_events PROPERTIES LABELS unit TIMEOUT 600)

# ---- fuzz targets (fuzz/, GRAINS_FUZZ=ON; scripts/fuzz.sh runs them) ---------
# Outside the fuzz build, the targets whose seeds follow a file layout (checkpoints,
# data.h5) are replayed on their committed seeds by the unit suite, each seed required
# to pass its reader (fuzz/replay_main.c): a layout change that leaves the seeds stale
# fails here instead of silently stopping every mutation at the first check.
if(NOT GRAINS_FUZZ)
  foreach(name checkpoint analyze)
    add_executable(fuzz_replay_${name} fuzz/fuzz_${name}.c fuzz/replay_main.c)
    grains_library_for(${CMAKE_SOURCE_DIR}/fuzz/fuzz_${name}.c lib)
    target_link_libraries(fuzz_replay_${name} PRIVATE ${lib})
    add_test(NAME test_fuzz_seeds_${name} COMMAND fuzz_replay_${name} ${CMAKE_SOURCE_DIR}/fuzz/corpus/${name})
    set_tests_properties(test_fuzz_seeds_${name} PROPERTIES LABELS unit TIMEOUT 300
      ENVIRONMENT "${GRAINS_TEST_ENV};GRAINS_FUZZ_SEEDS=1")
  endforeach()
endif()
# One per reader of user input; docs/fuzzing.md lists what each one feeds.
if(GRAINS_FUZZ)
  set(GRAINS_FUZZ_TARGETS config spec preset checkpoint analyze aggregate values)
  foreach(name ${GRAINS_FUZZ_TARGETS})
    add_executable(fuzz_${name} fuzz/fuzz_${name}.c)
    grains_library_for(${CMAKE_SOURCE_DIR}/fuzz/fuzz_${name}.c lib)
    target_link_libraries(fuzz_${name} PRIVATE ${lib})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    list(APPEND GRAINS_FUZZ_EXECUTABLES fuzz_${name})
  endforeach()
  add_executable(fuzz_make_seeds fuzz/make_seeds.c)            # small data.h5 seeds
  grains_library_for(${CMAKE_SOURCE_DIR}/fuzz/make_seeds.c lib)
  target_link_libraries(fuzz_make_seeds PRIVATE ${lib})
  add_custom_target(fuzz DEPENDS ${GRAINS_FUZZ_EXECUTABLES} fuzz_make_seeds)
endif()

# ==== BEGIN python-pkg: libgrains.so (the stable C API) and the Python tests ====
# libgrains.so exports only include/grains/api.h (src/api/libgrains.map); it is linked
# from the static libraries (position-independent, above). Issue 14.
if(NOT GRAINS_FUZZ)
  # -fPIC alone lets every global function be interposed, which stops GCC inlining them
  # within their file; nothing is interposed here (the version script keeps them local)
  target_compile_options(grains_core PRIVATE -fno-semantic-interposition)
  target_compile_options(grains_app PRIVATE -fno-semantic-interposition)
  add_library(grains_shared SHARED src/api/api.c)
  set_target_properties(grains_shared PROPERTIES OUTPUT_NAME grains
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
    LINK_DEPENDS ${CMAKE_SOURCE_DIR}/src/api/libgrains.map)
  target_link_libraries(grains_shared PRIVATE grains_app)
  target_link_options(grains_shared PRIVATE -Wl,--version-script=${CMAKE_SOURCE_DIR}/src/api/libgrains.map
    -Wl,--as-needed)
  if(NOT GRAINS_SANITIZE)
    target_link_options(grains_shared PRIVATE -Wl,-z,defs)  # every symbol resolved: loads on its own
  endif()

  # The C API through dlopen of the library itself (tests/unit/test_api.c, ctest -L unit).
  target_compile_definitions(test_api PRIVATE GRAINS_SHARED_LIBRARY="$<TARGET_FILE:grains_shared>")
  target_link_libraries(test_api PRIVATE ${CMAKE_DL_LIBS})
  add_dependencies(test_api grains_shared)

  # The Python package (python/grains) with python3-pytest, in the default suite.
  # Under the sanitizers the tests that load libgrains.so into python are skipped: an
  # ASan library needs libasan preloaded into the interpreter (LD_PRELOAD), which is
  # fragile (python's own allocations, leak reports at exit); test_api covers the
  # library there, and the rest of the Python tests run against the ASan grains CLI.
  set(GRAINS_PYTHON_ENV "GRAINS_CLI=$<TARGET_FILE:grains>" "PYTHONPATH=${CMAKE_SOURCE_DIR}/python"
    "PYTHONDONTWRITEBYTECODE=1" "MPLBACKEND=Agg")
  if(GRAINS_SANITIZE)
    list(APPEND GRAINS_PYTHON_ENV "GRAINS_LIBRARY_SKIP=the sanitizer build's libgrains.so needs libasan preloaded into python (fragile), test_api covers the library in this build")
    list(APPEND GRAINS_PYTHON_ENV "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/fuzz/lsan.supp:print_suppressions=0")
  else()
    list(APPEND GRAINS_PYTHON_ENV "GRAINS_LIBRARY=$<TARGET_FILE:grains_shared>")
  endif()
  add_test(NAME test_python COMMAND /usr/bin/python3 -m pytest -q -rs -p no:cacheprovider ${CMAKE_SOURCE_DIR}/python/tests)
  set_tests_properties(test_python PROPERTIES LABELS unit TIMEOUT 600 ENVIRONMENT "${GRAINS_PYTHON_ENV}")
else()
  # fuzzing builds (scripts/fuzz.sh builds only the fuzz targets) have no libgrains.so
  set_target_properties(test_api PROPERTIES EXCLUDE_FROM_ALL ON)
  set_tests_properties(test_api PROPERTIES DISABLED TRUE)
endif()
# ==== END python-pkg ====

# ==== BEGIN install: cmake --install build --prefix P (issue 27) ====
# P/include/grains/*.h, P/lib/libgrains.so.0 (-> .so.0.1.0; the stable C API),
# P/lib/libgrains.a (the whole library: core, app and the C API), P/lib/pkgconfig/grains.pc,
# P/lib/cmake/grains/ (find_package(grains): grains::grains, grains::grains_static),
# P/bin/grains, P/share/man/man1/grains.1, P/share/grains/presets/ (grains reproduce).
if(NOT GRAINS_FUZZ)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  target_include_directories(grains_shared INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(grains_shared PROPERTIES EXPORT_NAME grains)

  # libgrains.a: the objects of both layers and the C API in one archive
  add_library(grains_static STATIC $<TARGET_OBJECTS:grains_core> $<TARGET_OBJECTS:grains_app> src/api/api.c)
  target_include_directories(grains_static PRIVATE ${CMAKE_SOURCE_DIR}/include ${RANDOM123_INCLUDE_DIR}
    INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(grains_static PUBLIC PkgConfig::GSL PkgConfig::HDF5 PkgConfig::CJSON PkgConfig::ZLIB
    PkgConfig::CAIRO ${MATH_LIBRARY})
  set(GRAINS_STATIC_MPI 0)
  set(GRAINS_PC_REQUIRES_PRIVATE "gsl hdf5 libcjson zlib cairo")
  if(TARGET MPI::MPI_C)
    target_link_libraries(grains_static PUBLIC MPI::MPI_C)
    set(GRAINS_STATIC_MPI 1)
    string(APPEND GRAINS_PC_REQUIRES_PRIVATE " ompi-c")
  endif()
  set_target_properties(grains_static PROPERTIES OUTPUT_NAME grains)

  install(TARGETS grains RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(TARGETS grains_shared grains_static EXPORT grainsTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/grains DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
  install(DIRECTORY presets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/grains/presets)

  set(GRAINS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/grains)
  install(EXPORT grainsTargets NAMESPACE grains:: DESTINATION ${GRAINS_CMAKE_DIR})
  configure_package_config_file(cmake/grainsConfig.cmake.in ${CMAKE_BINARY_DIR}/grainsConfig.cmake
    INSTALL_DESTINATION ${GRAINS_CMAKE_DIR})
  write_basic_package_version_file(${CMAKE_BINARY_DIR}/grainsConfigVersion.cmake COMPATIBILITY SameMajorVersion)
  install(FILES ${CMAKE_BINARY_DIR}/grainsConfig.cmake ${CMAKE_BINARY_DIR}/grainsConfigVersion.cmake
    DESTINATION ${GRAINS_CMAKE_DIR})

  # grains.pc, relocatable (prefix from the file's own place, ${pcfiledir})
  file(RELATIVE_PATH GRAINS_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
  string(REGEX REPLACE "/$" "" GRAINS_PC_TO_PREFIX "${GRAINS_PC_TO_PREFIX}")
  configure_file(cmake/grains.pc.in ${CMAKE_BINARY_DIR}/grains.pc @ONLY)
  install(FILES ${CMAKE_BINARY_DIR}/grains.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

  # grains.1 from the help texts (cmake/manpage.cmake)
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/grains.1
    COMMAND ${CMAKE_COMMAND} -DGRAINS_EXE=$<TARGET_FILE:grains> -DOUT=${CMAKE_BINARY_DIR}/grains.1
      -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/manpage.cmake
    DEPENDS grains ${CMAKE_SOURCE_DIR}/cmake/manpage.cmake VERBATIM)
  add_custom_target(manpage ALL DEPENDS ${CMAKE_BINARY_DIR}/grains.1)
  install(FILES ${CMAKE_BINARY_DIR}/grains.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)

  # installs into a temporary prefix and builds tests/install/example.c both ways; not
  # under the sanitizers (a program without -fsanitize cannot load an ASan libgrains.so,
  # nor can python without libasan preloaded: see test_python above)
  if(NOT GRAINS_SANITIZE)
  add_test(NAME test_install COMMAND bash ${CMAKE_SOURCE_DIR}/tests/install/test_install.sh
    ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
  set_tests_properties(test_install PROPERTIES LABELS unit TIMEOUT 600)
  # pip install of python/ into a temporary venv, then grains.run and grains.sweep
  add_test(NAME test_python_install COMMAND bash ${CMAKE_SOURCE_DIR}/tests/install/test_python_install.sh
    ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
  set_tests_properties(test_python_install PROPERTIES LABELS unit TIMEOUT 600)
  endif()
endif()
# ==== END install ====
