cmake_minimum_required(VERSION 3.18)
project(spraybed VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O2 -g")

option(SB_WERROR "Treat warnings as errors" ON)
option(SB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(SB_WERROR)
  add_compile_options(-Werror)
endif()
if(SB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SB_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET petsc)
pkg_check_modules(MPIC REQUIRED IMPORTED_TARGET ompi-c)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-openmpi)
pkg_check_modules(LIBCONFIG REQUIRED IMPORTED_TARGET libconfig)
pkg_check_modules(UDUNITS REQUIRED IMPORTED_TARGET udunits)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

include_directories(${CMAKE_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated)
configure_file(src/core/sb_version.h.in ${CMAKE_BINARY_DIR}/generated/sb_version.h @ONLY)

# One static library per module (DESIGN section 2); dependencies flow downward.
# sb_module(NAME DEPS...) globs src/NAME/*.c.
set(SB_MODULES "")
function(sb_module name)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${name}/*.c)
  list(FILTER srcs EXCLUDE REGEX "/main\\.c$")
  if(srcs)
    add_library(sb_${name} STATIC ${srcs})
    target_link_libraries(sb_${name} PUBLIC ${ARGN})
  else()
    add_library(sb_${name} INTERFACE)
    target_link_libraries(sb_${name} INTERFACE ${ARGN})
  endif()
  set(SB_MODULES ${SB_MODULES} sb_${name} PARENT_SCOPE)
endfunction()

set(SB_EXT PkgConfig::PETSC PkgConfig::MPIC m)
sb_module(core     ${SB_EXT} PkgConfig::LIBCONFIG PkgConfig::UDUNITS PkgConfig::HDF5)
sb_module(thermo   sb_core)
sb_module(closure  sb_thermo)
sb_module(grid     sb_closure)
sb_module(io       sb_core PkgConfig::HDF5)
sb_module(gas      sb_grid sb_io)
sb_module(dem      sb_closure sb_io)
# The DEM pair kernel is written for the vectoriser (docs/dem.md): -O3 vectorises its
# batch loops, -fno-math-errno lets it vectorise the square roots, -fno-trapping-math lets
# it evaluate both arms of the branch-free limits.  -ffp-contract=off: no fused multiply-adds
# in the x86-64-v3 clone, which would make a*b + c*d depend on the order of its terms (the
# contact-point velocity r_i w_i + r_j w_j): a pair across a rank boundary, computed by both
# ranks with i and j swapped (docs/parallel.md), must give exactly opposite forces and the
# same history, and both clones then give the same bits.
set_source_files_properties(src/dem/sb_dem.c PROPERTIES COMPILE_OPTIONS
  "$<$<NOT:$<CONFIG:Debug>>:-O3;-fno-math-errno;-fno-trapping-math>;-ffp-contract=off")
sb_module(track    sb_core sb_io PkgConfig::HDF5)
sb_module(spray    sb_gas sb_dem sb_track sb_io)
sb_module(couple   sb_spray sb_gas sb_dem sb_track sb_io)
sb_module(workflow sb_couple)
sb_module(analysis sb_track PkgConfig::GSL PkgConfig::PLPLOT z)
sb_module(cli      sb_workflow sb_couple sb_analysis)

# libspraybed: everything below the command line.
add_library(spraybed_lib INTERFACE)
target_link_libraries(spraybed_lib INTERFACE sb_workflow sb_couple sb_analysis)

add_executable(spraybed src/cli/main.c)
target_link_libraries(spraybed PRIVATE sb_cli)

enable_testing()
set(SB_TEST_ENV
  "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_ess_singleton_isolated=1;OMPI_MCA_rmaps_base_oversubscribe=1;SPRAYBED=${CMAKE_BINARY_DIR}/spraybed;SB_SOURCE_DIR=${CMAKE_SOURCE_DIR};ASAN_OPTIONS=detect_leaks=0:abort_on_error=0;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")

# Each test gets an Open MPI session directory of its own (concurrent singletons
# sharing one race in Open MPI's clean-up).
# Unit tests: tests/unit/test_<module>_<what>.c links sb_<module>.
file(GLOB unit_tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/unit/test_*.c)
foreach(src ${unit_tests})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "^test_([a-z]+).*" "\\1" mod ${name})
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sb_${mod} PkgConfig::CMOCKA)
  add_test(NAME unit/${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/mpi-tmp/${name})
  # The unit tests run with LeakSanitizer on in the sanitizer build (ASAN_OPTIONS below
  # overrides SB_TEST_ENV's): whole stacks, so that tests/lsan.supp can name the MPI and
  # PETSc initialisation that keeps memory until exit; a leak of our code fails the test.
  set_tests_properties(unit/${name} PROPERTIES LABELS unit TIMEOUT 300
    ENVIRONMENT "${SB_TEST_ENV};OMPI_MCA_orte_tmpdir_base=${CMAKE_BINARY_DIR}/mpi-tmp/${name};ASAN_OPTIONS=detect_leaks=1:fast_unwind_on_malloc=0:abort_on_error=0;LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0")
endforeach()

# Physics validation tests: tests/physics/*.c, linked against the whole library.
file(GLOB phys_tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/physics/*.c)
foreach(src ${phys_tests})
  get_filename_component(name ${src} NAME_WE)
  add_executable(phys_${name} ${src})
  target_link_libraries(phys_${name} PRIVATE spraybed_lib PkgConfig::CMOCKA)
  add_test(NAME physics/${name} COMMAND phys_${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/mpi-tmp/phys_${name})
  set_tests_properties(physics/${name} PROPERTIES LABELS physics TIMEOUT 600
    ENVIRONMENT "${SB_TEST_ENV};OMPI_MCA_orte_tmpdir_base=${CMAKE_BINARY_DIR}/mpi-tmp/phys_${name}")
endforeach()

# Multi-rank variants are declared in the test's own source, by a line
#   /* ctest: ranks 2 4 */
# which adds physics/NAME_np2 and physics/NAME_np4 (mpirun -np N of the same program).
foreach(src ${phys_tests})
  get_filename_component(name ${src} NAME_WE)
  file(STRINGS ${src} rank_decl REGEX "^/\\* ctest: ranks [0-9 ]+\\*/")
  if(rank_decl)
    string(REGEX REPLACE "^/\\* ctest: ranks ([0-9 ]+) \\*/.*" "\\1" ranks "${rank_decl}")
    string(REPLACE " " ";" ranks "${ranks}")
    foreach(np ${ranks})
      add_test(NAME physics/${name}_np${np} COMMAND mpirun --oversubscribe -np ${np} $<TARGET_FILE:phys_${name}>
               WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests)
      set_tests_properties(physics/${name}_np${np} PROPERTIES LABELS physics ENVIRONMENT "${SB_TEST_ENV}" TIMEOUT 600)
    endforeach()
  endif()
endforeach()

# End-to-end command-line tests: tests/cli/*.sh, run against the built program.
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/cli/*.sh)
foreach(src ${cli_tests})
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME cli/${name} COMMAND bash ${src} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/mpi-tmp/cli_${name})
  set_tests_properties(cli/${name} PROPERTIES LABELS cli TIMEOUT 600 SKIP_RETURN_CODE 77
    ENVIRONMENT "${SB_TEST_ENV};OMPI_MCA_orte_tmpdir_base=${CMAKE_BINARY_DIR}/mpi-tmp/cli_${name}")
endforeach()
# exit 77: skipped (a tool the test needs is missing; the test says which)
set_tests_properties(cli/track_pandas PROPERTIES SKIP_RETURN_CODE 77)

# Benchmark drivers (bench/<name>/bench_*.c; run on purpose through bench/<name>/run).
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*/bench_*.c)
foreach(src ${bench_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sb_couple)
endforeach()

# libFuzzer targets (clang only): cmake -DCMAKE_C_COMPILER=clang -DSB_FUZZ=ON; run by
# scripts/fuzz.sh.
option(SB_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(SB_FUZZ)
  file(GLOB fuzz_targets CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_*.c)
  foreach(src ${fuzz_targets})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${name} PRIVATE spraybed_lib)
  endforeach()
endif()
