# CMakeLists.txt: build of deshell (generated kernels + runtime library + CLI + tests + benchmarks).
cmake_minimum_required(VERSION 3.18)
project(deshell VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS ON)            # gnu11: M_PI etc. in generated code
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O2")
add_compile_options(-Wall -Wextra)

option(DESHELL_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(DESHELL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- dependencies -------------------------------------------------------------------------
find_package(GSL QUIET)
if(NOT GSL_FOUND)
  message(FATAL_ERROR "GSL not found: install the Debian package libgsl-dev")
endif()

find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
if(NOT SUITESPARSE_INCLUDE_DIR)
  message(FATAL_ERROR "CHOLMOD headers not found: install the Debian package libsuitesparse-dev")
endif()
set(SUITESPARSE_LIBRARIES "")
foreach(lib cholmod umfpack amd colamd camd ccolamd suitesparseconfig)
  find_library(SS_${lib}_LIB ${lib})
  if(NOT SS_${lib}_LIB)
    message(FATAL_ERROR "lib${lib} not found: install the Debian package libsuitesparse-dev")
  endif()
  list(APPEND SUITESPARSE_LIBRARIES ${SS_${lib}_LIB})
endforeach()

set(HDF5_PREFER_PARALLEL OFF)
find_package(HDF5 QUIET COMPONENTS C)
if(NOT HDF5_FOUND)
  message(FATAL_ERROR "HDF5 not found: install the Debian package libhdf5-dev")
endif()

find_library(LAPACK_LIB lapack)
find_library(BLAS_LIB blas)
if(NOT LAPACK_LIB OR NOT BLAS_LIB)
  message(FATAL_ERROR "LAPACK/BLAS not found: install liblapack-dev (pulled in by libsuitesparse-dev) and libopenblas0-pthread")
endif()

find_path(GMSH_INCLUDE_DIR gmshc.h)
find_library(GMSH_LIB gmsh)
if(GMSH_INCLUDE_DIR AND GMSH_LIB)
  set(DESHELL_HAVE_GMSH ON)
else()
  message(FATAL_ERROR "Gmsh C API not found: install the Debian package libgmsh-dev")
endif()

# Start-up: HDF5 and SuiteSparse are linked from their static archives where the system has them
# (Debian's -dev packages do), so a run does not load and relocate their shared objects: Debian's libhdf5
# alone pulls ~30 (libcurl, OpenSSL, GnuTLS, LDAP, Kerberos, ... for its remote-file driver, which deshell
# does not use) and costs ~12 ms per process. BLAS and LAPACK stay shared (the system's choice through
# Debian's alternatives, OpenBLAS by default); so do METIS (no archive), OpenMP, libm and GSL: libgsl.so's
# BLAS calls (gsl_linalg_LU_* in the Regge set-up) bind to the process's CBLAS, OpenBLAS's, while a static
# libgsl.a would bring GSL's own reference CBLAS and change results in the last bits.
option(DESHELL_STATIC_DEPS "Link HDF5 and SuiteSparse from static archives where they exist (start-up)" ON)
set(DESHELL_HDF5_LIBS ${HDF5_C_LIBRARIES})
set(DESHELL_SS_LIBS ${SUITESPARSE_LIBRARIES})
set(DESHELL_GSL_LIBS GSL::gsl)
if(DESHELL_STATIC_DEPS)
  get_filename_component(HDF5_LIB_DIR "${HDF5_C_LIBRARY_hdf5}" DIRECTORY)
  find_library(HDF5_STATIC_LIB NAMES libhdf5.a PATHS ${HDF5_LIB_DIR} NO_DEFAULT_PATH)
  find_library(SZ_LIB sz)
  find_library(Z_LIB z)
  if(HDF5_STATIC_LIB AND SZ_LIB AND Z_LIB)
    set(DESHELL_HDF5_LIBS ${HDF5_STATIC_LIB} ${SZ_LIB} ${Z_LIB} dl m)
  endif()
  set(ss_static "")
  foreach(lib umfpack cholmod ccolamd camd colamd amd suitesparseconfig)   # dependency order
    find_library(SS_${lib}_STATIC_LIB lib${lib}.a)
    if(SS_${lib}_STATIC_LIB)
      list(APPEND ss_static ${SS_${lib}_STATIC_LIB})
    endif()
  endforeach()
  find_library(METIS_LIB NAMES metis libmetis.so.5)   # libcholmod.a calls METIS; Debian has no libmetis.a
  list(LENGTH ss_static n_ss_static)
  if(n_ss_static EQUAL 7 AND METIS_LIB)
    set(DESHELL_SS_LIBS ${ss_static} ${METIS_LIB})
  endif()
  message(STATUS "deshell: HDF5 ${DESHELL_HDF5_LIBS}; SuiteSparse ${DESHELL_SS_LIBS}")
endif()

# Python + SymPy are needed to regenerate generated/ (the committed files are used for the build).
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)   # Debian's interpreter and python3-sympy, not a PATH shim
endif()
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import sympy; print(sympy.__version__)"
                  OUTPUT_VARIABLE SYMPY_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE SYMPY_RC ERROR_QUIET)
endif()
if(NOT Python3_FOUND OR NOT SYMPY_RC EQUAL 0)
  message(FATAL_ERROR "Python 3 with SymPy not found: install the Debian package python3-sympy")
endif()
message(STATUS "deshell: generator interpreter ${Python3_EXECUTABLE}, SymPy ${SYMPY_VERSION}")

find_package(OpenMP QUIET COMPONENTS C)

# ---- library ------------------------------------------------------------------------------
file(GLOB GENERATED_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/generated/*.c)
file(GLOB RUNTIME_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/runtime/*/*.c)
list(REMOVE_ITEM RUNTIME_SOURCES ${CMAKE_SOURCE_DIR}/runtime/app/cli.c ${CMAKE_SOURCE_DIR}/runtime/app/startup.c)
# the Gmsh side of the mesh reader is the helper program deshell-gmsh (below), not part of the library
set(GMSH_HELPER_SOURCES ${CMAKE_SOURCE_DIR}/runtime/mesh/gmsh_helper.c ${CMAKE_SOURCE_DIR}/runtime/mesh/gmsh_session.c
    ${CMAKE_SOURCE_DIR}/runtime/mesh/gmsh_sandbox.c)
list(REMOVE_ITEM RUNTIME_SOURCES ${GMSH_HELPER_SOURCES})

add_library(dsk_generated STATIC ${GENERATED_SOURCES})
# generated code includes only the kernel ABI (runtime/kernels/kernel_abi.h) and the standard headers
target_include_directories(dsk_generated PUBLIC ${CMAKE_SOURCE_DIR}/runtime/kernels ${CMAKE_SOURCE_DIR}/generated)
# generated code: no warnings about unused CSE temporaries of specialised variants
target_compile_options(dsk_generated PRIVATE -Wno-unused-variable -Wno-unused-parameter)
# the point loops of the kernels vectorise (issue #7): sqrt without the errno branch, the vectoriser
# with its normal cost model (-O2 alone only vectorises loops whose trip count is known). Neither
# changes a result: every point is computed by the same operations in the same order, no
# reassociation, no contraction (no -ffast-math, and the AVX2 clone has no FMA).
if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
  target_compile_options(dsk_generated PRIVATE -fno-math-errno -ftree-vectorize -fvect-cost-model=dynamic)
else()
  target_compile_options(dsk_generated PRIVATE -fno-math-errno)
endif()
# GCC function multiversioning (kernel_abi.h DSK_CLONES): an AVX2 clone of every kernel, picked at
# load time, so the portable binary uses 4-wide vectors where the machine has them
option(DESHELL_KERNEL_CLONES "AVX2 clones of the generated kernels (target_clones, if supported)" ON)
if(DESHELL_KERNEL_CLONES)
  include(CheckCSourceCompiles)
  check_c_source_compiles("
    __attribute__((target_clones(\"avx2\", \"default\"))) double f(const double *x, int n)
    { double s = 0; for (int i = 0; i < n; i++) s += x[i]; return s; }
    int main(void) { double x[2] = {1, 2}; return f(x, 2) == 3.0 ? 0 : 1; }" DESHELL_HAVE_TARGET_CLONES)
  if(DESHELL_HAVE_TARGET_CLONES)
    target_compile_definitions(dsk_generated PRIVATE DSK_HAVE_TARGET_CLONES)
  endif()
endif()

add_library(deshell_core STATIC ${RUNTIME_SOURCES})
# the build's identity (deshell --version, runtime/app/version.c): version, git commit, build type, and the
# SymPy version and input hash the committed kernels were generated with (their registry's banner)
file(STRINGS ${CMAKE_SOURCE_DIR}/generated/registry.c KERNELS_BANNER LIMIT_COUNT 4)
string(REGEX MATCH "SymPy ([0-9][0-9.]*[0-9])" _m "${KERNELS_BANNER}")
set(KERNELS_SYMPY "${CMAKE_MATCH_1}")
string(REGEX MATCH "sha256 ([0-9a-f]+)" _m "${KERNELS_BANNER}")
set(KERNELS_HASH "${CMAKE_MATCH_1}")
find_package(Git QUIET)
set(DESHELL_GIT "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} -C ${CMAKE_SOURCE_DIR} describe --always --dirty
                  OUTPUT_VARIABLE DESHELL_GIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
set_source_files_properties(${CMAKE_SOURCE_DIR}/runtime/app/version.c PROPERTIES COMPILE_DEFINITIONS
  "DESHELL_VERSION=\"${PROJECT_VERSION}\";DESHELL_GIT=\"${DESHELL_GIT}\";DESHELL_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\";DESHELL_KERNELS_SYMPY=\"${KERNELS_SYMPY}\";DESHELL_KERNELS_HASH=\"${KERNELS_HASH}\"")
# the through-thickness chaining loops over a batch of points and the paired solve of the static
# condensation (loops over right-hand sides) vectorise too (same rules as above; DSK_CLONES on
# their inner functions)
if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(${CMAKE_SOURCE_DIR}/runtime/shell/thickness.c ${CMAKE_SOURCE_DIR}/runtime/shell/condense.c PROPERTIES
                              COMPILE_OPTIONS "-ftree-vectorize;-fvect-cost-model=dynamic")
endif()
if(DESHELL_HAVE_TARGET_CLONES)
  target_compile_definitions(deshell_core PRIVATE DSK_HAVE_TARGET_CLONES)
endif()
target_include_directories(deshell_core PUBLIC ${CMAKE_SOURCE_DIR}/runtime ${CMAKE_SOURCE_DIR}/generated
                           ${SUITESPARSE_INCLUDE_DIR} ${HDF5_INCLUDE_DIRS})
# the static archives are not position-independent: a shared object linking deshell_core (libdeshell.so,
# whose target sets DESHELL_SHARED_DEPS) takes the shared HDF5 and SuiteSparse instead
set(deps_static ${DESHELL_SS_LIBS} ${DESHELL_HDF5_LIBS})
set(deps_shared ${SUITESPARSE_LIBRARIES} ${HDF5_C_LIBRARIES})
target_link_libraries(deshell_core PUBLIC dsk_generated ${DESHELL_GSL_LIBS}
                      "$<IF:$<BOOL:$<TARGET_PROPERTY:DESHELL_SHARED_DEPS>>,${deps_shared},${deps_static}>"
                      ${LAPACK_LIB} ${BLAS_LIB} m)
if(OpenMP_C_FOUND)
  target_link_libraries(deshell_core PUBLIC OpenMP::OpenMP_C)
endif()

# startup.c: settings made before the libraries initialise (.preinit_array: executables only)
add_executable(deshell ${CMAKE_SOURCE_DIR}/runtime/app/cli.c ${CMAKE_SOURCE_DIR}/runtime/app/startup.c)
target_link_libraries(deshell PRIVATE deshell_core)

# the man page, from the same help text as `deshell --help` and `deshell help run` (deshell help --man)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/deshell.1 COMMAND deshell help --man > ${CMAKE_BINARY_DIR}/deshell.1
                   DEPENDS deshell COMMENT "man page deshell.1")
add_custom_target(man ALL DEPENDS ${CMAKE_BINARY_DIR}/deshell.1)
include(GNUInstallDirs)
install(FILES ${CMAKE_BINARY_DIR}/deshell.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)

# deshell-gmsh: the one program that links libgmsh (OpenCASCADE, FLTK, MED, ...: ~90 shared libraries).
# deshell runs it, from its own directory, only for scenes that read a .msh or .geo file
# (runtime/mesh/gmsh_proto.h), so other runs do not pay for loading Gmsh.
add_executable(deshell-gmsh ${GMSH_HELPER_SOURCES} ${CMAKE_SOURCE_DIR}/runtime/core/ctx.c
               ${CMAKE_SOURCE_DIR}/runtime/mesh/mesh.c)
target_include_directories(deshell-gmsh PRIVATE ${CMAKE_SOURCE_DIR}/runtime ${GMSH_INCLUDE_DIR})
target_link_libraries(deshell-gmsh PRIVATE ${GMSH_LIB} GSL::gsl m)
add_dependencies(deshell deshell-gmsh)

# ---- the shared library: libdeshell.so, the interface of runtime/deshell.h -----------------------
# The static libraries above are compiled position-independent (as the PIE executables already are; no
# semantic interposition, so the code and its results are the same) and linked whole into libdeshell.so,
# which exports only the functions runtime/deshell.h declares (a version script made from that header).
# Programs use it through deshell.h and pkg-config; the Python package loads it with ctypes.
set_target_properties(dsk_generated deshell_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
  target_compile_options(dsk_generated PRIVATE -fno-semantic-interposition)
  target_compile_options(deshell_core PRIVATE -fno-semantic-interposition)
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/runtime/deshell.h)
file(STRINGS ${CMAKE_SOURCE_DIR}/runtime/deshell.h api_lines REGEX "^[a-z].*[ *]ds_[a-z0-9_]+\\(")
set(DESHELL_API_SYMBOLS "")
foreach(line ${api_lines})
  string(REGEX MATCH "(ds_[a-z0-9_]+)\\(" _m "${line}")
  list(APPEND DESHELL_API_SYMBOLS ${CMAKE_MATCH_1})
endforeach()
file(STRINGS ${CMAKE_SOURCE_DIR}/runtime/deshell.h api_version REGEX "^#define DESHELL_API_VERSION [0-9]+")
string(REGEX REPLACE "^#define DESHELL_API_VERSION ([0-9]+).*" "\\1" DESHELL_API_VERSION "${api_version}")
list(JOIN DESHELL_API_SYMBOLS ";\n    " api_list)
file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/deshell.map CONTENT
     "/* exported symbols of libdeshell.so: the functions of runtime/deshell.h (made by CMake) */\nDESHELL_${DESHELL_API_VERSION} {\n  global:\n    ${api_list};\n  local:\n    *;\n};\n")
add_library(deshell_shared SHARED ${CMAKE_SOURCE_DIR}/runtime/deshell.h)
set_target_properties(deshell_shared PROPERTIES OUTPUT_NAME deshell LINKER_LANGUAGE C
                      VERSION ${DESHELL_API_VERSION}.${PROJECT_VERSION_MINOR}.${PROJECT_VERSION_PATCH} SOVERSION ${DESHELL_API_VERSION}
                      LINK_DEPENDS ${CMAKE_BINARY_DIR}/deshell.map DESHELL_SHARED_DEPS ON)
target_link_libraries(deshell_shared PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,deshell_core>")
target_link_options(deshell_shared PRIVATE "LINKER:--version-script=${CMAKE_BINARY_DIR}/deshell.map"
                    "LINKER:--no-undefined")

# ---- tests: one executable and one ctest per tests/t[0-9]*.c ------------------------------------
# A test source may declare, in its first 30 lines:
#   TEST_LABELS: long            (ctest labels; "long" tests are skipped by the default run)
#   TEST_ARGS: ...               (command-line arguments)
#   TEST_TIMEOUT: 600
# Tests labelled "long" (studies, refinement sequences) are registered only with
# -DDESHELL_LONG_TESTS=ON, so the default `ctest` run skips them; run them with `ctest -L long`.
option(DESHELL_LONG_TESTS "Register the long studies (label long) as tests" OFF)
enable_testing()
# Every test writes the figures it measures to results/<test>.tsv in the build tree (DESHELL_RESULTS;
# format in tests/testutil.h); docs/render_verification.py renders docs/verification.md from them.
# DESHELL_BUILD names the build in those files.
set(DESHELL_RESULTS_DIR ${CMAKE_BINARY_DIR}/results)
file(MAKE_DIRECTORY ${DESHELL_RESULTS_DIR})
set(DESHELL_BUILD_NAME ${CMAKE_BUILD_TYPE})
if(DESHELL_SANITIZE)
  string(APPEND DESHELL_BUILD_NAME "+ASan+UBSan")
endif()
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/t[0-9]*.c)
foreach(src ${TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  add_dependencies(${name} deshell-gmsh)
  if(name MATCHES "^t9[0-9][0-9]_")   # t9xx: the public interface, through libdeshell.so and deshell.h alone
    target_link_libraries(${name} PRIVATE deshell_shared m)
    target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/runtime)
  else()
    target_link_libraries(${name} PRIVATE deshell_core)
  endif()
  if(name MATCHES "^t(102_lagrange|112_mesh_gmsh)$")   # compare with / write files through the Gmsh API
    target_include_directories(${name} PRIVATE ${GMSH_INCLUDE_DIR})
    target_link_libraries(${name} PRIVATE ${GMSH_LIB})
  endif()
  file(STRINGS ${src} head LIMIT_COUNT 30)
  set(labels "")
  set(args "")
  set(timeout 600)
  foreach(line ${head})
    if(line MATCHES "TEST_LABELS: *([a-z_ ]+)")
      string(REPLACE " " ";" labels "${CMAKE_MATCH_1}")
    endif()
    if(line MATCHES "TEST_ARGS: *(.*)$")
      separate_arguments(args UNIX_COMMAND "${CMAKE_MATCH_1}")
    endif()
    if(line MATCHES "TEST_TIMEOUT: *([0-9]+)")
      set(timeout ${CMAKE_MATCH_1})
    endif()
  endforeach()
  if("long" IN_LIST labels AND NOT DESHELL_LONG_TESTS)
    continue()
  endif()
  add_test(NAME ${name} COMMAND ${name} ${args} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${timeout}
                       ENVIRONMENT "DESHELL_BIN=$<TARGET_FILE:deshell>;DESHELL_SRC=${CMAKE_SOURCE_DIR};DESHELL_RESULTS=${DESHELL_RESULTS_DIR}/${name}.tsv;DESHELL_BUILD=${DESHELL_BUILD_NAME}")
  if(labels)
    set_tests_properties(${name} PROPERTIES LABELS "${labels}")
  endif()
endforeach()

# Shell-script tests (CLI contract, regeneration): tests/t[0-9]*.sh. Besides TEST_LABELS and TEST_TIMEOUT a
# script may declare TEST_SKIP_RETURN_CODE: N (the exit status with which it reports itself skipped, e.g.
# when an optional tool is not installed; ctest then lists it as skipped, neither passed nor failed).
file(GLOB TEST_SCRIPTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/t[0-9]*.sh)
foreach(src ${TEST_SCRIPTS})
  get_filename_component(name ${src} NAME_WE)
  file(STRINGS ${src} head LIMIT_COUNT 30)
  set(labels "")
  set(timeout 900)
  set(skip_code "")
  foreach(line ${head})
    if(line MATCHES "TEST_LABELS: *([a-z_ ]+)")
      string(REPLACE " " ";" labels "${CMAKE_MATCH_1}")
    endif()
    if(line MATCHES "TEST_TIMEOUT: *([0-9]+)")
      set(timeout ${CMAKE_MATCH_1})
    endif()
    if(line MATCHES "TEST_SKIP_RETURN_CODE: *([0-9]+)")
      set(skip_code ${CMAKE_MATCH_1})
    endif()
  endforeach()
  if("long" IN_LIST labels AND NOT DESHELL_LONG_TESTS)
    continue()
  endif()
  add_test(NAME ${name} COMMAND bash ${src} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${timeout}
                       ENVIRONMENT "DESHELL_BIN=$<TARGET_FILE:deshell>;DESHELL_SRC=${CMAKE_SOURCE_DIR};PYTHON=${Python3_EXECUTABLE};DESHELL_RESULTS=${DESHELL_RESULTS_DIR}/${name}.tsv;DESHELL_BUILD=${DESHELL_BUILD_NAME}")
  if(labels)
    set_tests_properties(${name} PROPERTIES LABELS "${labels}")
  endif()
  if(skip_code)
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE ${skip_code})
  endif()
endforeach()

# ---- fuzz targets (clang + libFuzzer; not part of ctest) -------------------------------------
# cmake -B build-fuzz -DDESHELL_FUZZ=ON -DCMAKE_C_COMPILER=clang -DCMAKE_BUILD_TYPE=RelWithDebInfo
# (Debian: clang and libclang-rt-14-dev, which ships libclang_rt.fuzzer). Each fuzz/fuzz_*.c is one
# target, built from only the runtime files it needs, all of them with ASan + UBSan + fuzzer coverage.
option(DESHELL_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(DESHELL_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "DESHELL_FUZZ needs clang: -DCMAKE_C_COMPILER=clang (Debian: clang, libclang-rt-14-dev)")
  endif()
  set(FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  set(FUZZ_SOURCES_fuzz_params runtime/core/ctx.c runtime/core/params.c)
  # the reader's two halves in one process: the Gmsh session runs in a forked child, the rest here
  set(FUZZ_SOURCES_fuzz_mesh_gmsh runtime/core/ctx.c runtime/mesh/mesh.c runtime/mesh/mesh_gmsh.c
      runtime/mesh/gmsh_session.c)
  # deshell's side alone, on a stream of arbitrary bytes from a (hostile) helper
  set(FUZZ_SOURCES_fuzz_gmsh_stream runtime/core/ctx.c runtime/mesh/mesh.c runtime/mesh/mesh_gmsh.c)
  set(FUZZ_SOURCES_fuzz_restart runtime/core/ctx.c runtime/core/params.c runtime/io/restart.c)
  foreach(name fuzz_params fuzz_mesh_gmsh fuzz_gmsh_stream fuzz_restart)
    set(srcs ${CMAKE_SOURCE_DIR}/fuzz/${name}.c)
    foreach(f ${FUZZ_SOURCES_${name}})
      list(APPEND srcs ${CMAKE_SOURCE_DIR}/${f})
    endforeach()
    add_executable(${name} ${srcs})
    target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/runtime ${GMSH_INCLUDE_DIR})
    target_compile_options(${name} PRIVATE ${FUZZ_FLAGS})
    target_link_options(${name} PRIVATE ${FUZZ_FLAGS})
    target_link_libraries(${name} PRIVATE GSL::gsl ${GMSH_LIB} m)
  endforeach()
  # the checkpoint target derives its cases from the seed checkpoints
  target_compile_definitions(fuzz_restart PRIVATE FUZZ_RESTART_SEEDS="${CMAKE_SOURCE_DIR}/fuzz/corpus/restart")
endif()

# ---- benchmarks (built, never run by ctest) -------------------------------------------------
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.c)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE deshell_core)
endforeach()

# ---- the Python package (python/deshell: ctypes on libdeshell.so) ------------------------------
# Built into build/python/deshell (PYTHONPATH=build/python), with deshell/_paths.py pointing at this
# build's library and the source tree's cases; installed with its own _paths.py pointing at the installed
# library and cases, by paths relative to the package, so a moved or DESTDIR-staged prefix still works.
include(GNUInstallDirs)
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(py_default "lib/python3/dist-packages")
elseif(CMAKE_INSTALL_PREFIX STREQUAL "/usr/local")
  set(py_default "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages")
else()
  set(py_default "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages")
endif()
set(DESHELL_PYTHON_INSTALL_DIR "${py_default}" CACHE STRING
    "Where `cmake --install` puts the Python package deshell, relative to the prefix (Debian's python3 reads
     lib/python3/dist-packages under /usr and lib/python3.X/dist-packages under /usr/local)")
file(GLOB PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/python/deshell/*.py)
set(PY_BUILD_DIR ${CMAKE_BINARY_DIR}/python/deshell)
set(py_outputs "")
foreach(src ${PY_SOURCES})
  get_filename_component(f ${src} NAME)
  add_custom_command(OUTPUT ${PY_BUILD_DIR}/${f} COMMAND ${CMAKE_COMMAND} -E copy ${src} ${PY_BUILD_DIR}/${f}
                     DEPENDS ${src} COMMENT "python/deshell/${f}")
  list(APPEND py_outputs ${PY_BUILD_DIR}/${f})
endforeach()
set(DESHELL_PY_LIBRARY $<TARGET_FILE:deshell_shared>)
set(DESHELL_PY_CASES ${CMAKE_SOURCE_DIR}/cases)
set(DESHELL_PY_GMSH_HELPER $<TARGET_FILE:deshell-gmsh>)
configure_file(${CMAKE_SOURCE_DIR}/python/deshell/_paths.py.in ${CMAKE_BINARY_DIR}/_paths.build.py.in @ONLY)
file(GENERATE OUTPUT ${PY_BUILD_DIR}/_paths.py INPUT ${CMAKE_BINARY_DIR}/_paths.build.py.in)
file(RELATIVE_PATH DESHELL_PY_LIBRARY /p/${DESHELL_PYTHON_INSTALL_DIR}/deshell
     /p/${CMAKE_INSTALL_LIBDIR}/libdeshell.so.${DESHELL_API_VERSION})
file(RELATIVE_PATH DESHELL_PY_CASES /p/${DESHELL_PYTHON_INSTALL_DIR}/deshell /p/${CMAKE_INSTALL_DATADIR}/deshell/cases)
file(RELATIVE_PATH DESHELL_PY_GMSH_HELPER /p/${DESHELL_PYTHON_INSTALL_DIR}/deshell
     /p/${CMAKE_INSTALL_LIBEXECDIR}/deshell/deshell-gmsh)
configure_file(${CMAKE_SOURCE_DIR}/python/deshell/_paths.py.in ${CMAKE_BINARY_DIR}/python-install/_paths.py @ONLY)
add_custom_target(python_package ALL DEPENDS ${py_outputs} deshell_shared)
# the package's tests (python/tests, unittest) on the built package; under the sanitizers the ASan runtime
# must be loaded before the Python interpreter's libraries
set(py_test_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python;DESHELL_BIN=$<TARGET_FILE:deshell>;DESHELL_SRC=${CMAKE_SOURCE_DIR}")
if(DESHELL_SANITIZE)
  execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE asan_lib
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  string(APPEND py_test_env ";LD_PRELOAD=${asan_lib};ASAN_OPTIONS=detect_leaks=0")
endif()
add_test(NAME t903_python COMMAND ${Python3_EXECUTABLE} -m unittest discover -s ${CMAKE_SOURCE_DIR}/python/tests -v
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(t903_python PROPERTIES TIMEOUT 600 ENVIRONMENT "${py_test_env}")
# the example of the arc study's a/R sweep on two openings, each run checked against `deshell run`
add_test(NAME t904_example_arc_sweep COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/examples/arc_sweep.py
         --variants coupled --aspect 1 0.5 --check --bin $<TARGET_FILE:deshell>
         --out ${CMAKE_BINARY_DIR}/t904_arc_sweep WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(t904_example_arc_sweep PROPERTIES TIMEOUT 600 ENVIRONMENT "${py_test_env}")

# ---- install (GNUInstallDirs: bin, lib, include, share/deshell, share/doc/deshell) ------------------
# cmake --install build [--prefix DIR]: deshell, libdeshell.so with deshell.h and deshell.pc (relocatable:
# its prefix is found from the .pc file's own folder), the example scenes, the documentation with its
# figures (in the source tree's layout, so its links work), the examples and the Python package.
install(TARGETS deshell RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# the Gmsh helper where deshell looks for it: ../libexec/deshell/ from its own folder
if(NOT CMAKE_INSTALL_LIBEXECDIR STREQUAL "libexec")
  message(WARNING "CMAKE_INSTALL_LIBEXECDIR = ${CMAKE_INSTALL_LIBEXECDIR}: the installed deshell looks for its "
          "Gmsh helper in <prefix>/libexec/deshell (or $DESHELL_GMSH_HELPER)")
endif()
install(TARGETS deshell-gmsh RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/deshell)
install(TARGETS deshell_shared LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${CMAKE_SOURCE_DIR}/runtime/deshell.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
file(RELATIVE_PATH pc_prefix /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
string(REGEX REPLACE "/$" "" pc_prefix "${pc_prefix}")
file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/deshell.pc @ONLY CONTENT "prefix=\${pcfiledir}/@pc_prefix@
libdir=\${prefix}/@CMAKE_INSTALL_LIBDIR@
includedir=\${prefix}/@CMAKE_INSTALL_INCLUDEDIR@

Name: deshell
Description: finite elements for thin dielectric elastomer shells (runtime/deshell.h)
Version: @PROJECT_VERSION@
Libs: -L\${libdir} -ldeshell
Cflags: -I\${includedir}
")
install(FILES ${CMAKE_BINARY_DIR}/deshell.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
file(GLOB INSTALL_CASES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cases/*.ini ${CMAKE_SOURCE_DIR}/cases/*.geo)
install(FILES ${INSTALL_CASES} DESTINATION ${CMAKE_INSTALL_DATADIR}/deshell/cases)
install(FILES ${CMAKE_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/docs ${CMAKE_SOURCE_DIR}/examples DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/study DESTINATION ${CMAKE_INSTALL_DOCDIR} FILES_MATCHING PATTERN "*.png")
install(DIRECTORY ${CMAKE_SOURCE_DIR}/bench/results DESTINATION ${CMAKE_INSTALL_DOCDIR}/bench FILES_MATCHING PATTERN "*.png")
install(DIRECTORY ${CMAKE_SOURCE_DIR}/python/deshell DESTINATION ${DESHELL_PYTHON_INSTALL_DIR}
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
install(FILES ${CMAKE_BINARY_DIR}/python-install/_paths.py DESTINATION ${DESHELL_PYTHON_INSTALL_DIR}/deshell)
