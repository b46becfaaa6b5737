cmake_minimum_required(VERSION 3.18)
project(vmrheo VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(VMR_WERROR "Treat warnings as errors" OFF)
option(VMR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VMR_MPI "Build MPI support for sweeps" ON)
option(VMR_BUILD_TESTS "Build the test suite" ON)

include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
pkg_check_modules(QHULL REQUIRED IMPORTED_TARGET qhull_r)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)
# The output backends (docs/architecture.md, "Layers and libraries"): each is
# used when found, unless switched off; a backend left out makes its functions
# fail with VMR_ERR_UNSUPPORTED.
foreach(b PLPLOT CAIRO HDF5)
  string(TOLOWER ${b} mod)
  pkg_check_modules(${b} QUIET IMPORTED_TARGET ${mod})
  if(${b}_FOUND)
    set(VMR_DEFAULT_${b} ON)
  else()
    set(VMR_DEFAULT_${b} OFF)
  endif()
endforeach()
option(VMR_WITH_PLPLOT "Plots (vmrheo/plot.h) through PLplot" ${VMR_DEFAULT_PLPLOT})
option(VMR_WITH_CAIRO "Pictures of the tissue (vmrheo/picture.h) through cairo" ${VMR_DEFAULT_CAIRO})
option(VMR_WITH_HDF5 "HDF5 trajectories (vmrheo/trajectory.h)" ${VMR_DEFAULT_HDF5})
set(VMR_OUTPUT_BACKENDS)
set(VMR_OUTPUT_PC_REQUIRES)
foreach(b PLPLOT CAIRO HDF5)
  string(TOLOWER ${b} mod)
  if(VMR_WITH_${b})
    if(NOT ${b}_FOUND)
      message(FATAL_ERROR "VMR_WITH_${b}=ON but pkg-config finds no ${mod}: install it or pass -DVMR_WITH_${b}=OFF")
    endif()
    list(APPEND VMR_OUTPUT_BACKENDS PkgConfig::${b})
    string(APPEND VMR_OUTPUT_PC_REQUIRES " ${mod}")
    set(VMR_HAVE_${b} 1)
  else()
    set(VMR_HAVE_${b} 0)
  endif()
endforeach()
message(STATUS "vmrheo output backends: PLplot ${VMR_WITH_PLPLOT}, cairo ${VMR_WITH_CAIRO}, HDF5 ${VMR_WITH_HDF5}")
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)

# Bitwise reproducibility: no FMA contraction, no fast-math; strict IEEE.
set(VMR_FP_FLAGS -ffp-contract=off -fno-fast-math -fno-math-errno)
set(VMR_WARN_FLAGS -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes -Wno-unused-parameter)
if(VMR_WERROR)
  list(APPEND VMR_WARN_FLAGS -Werror)
endif()
if(VMR_SANITIZE)
  # float-cast-overflow is not part of gcc's "undefined" group (a double -> int of a
  # blown-up value is the bug class the fuzzer found in src/box.c)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined,float-cast-overflow)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()
# --- fuzzing (tests/fuzz, docs/reliability.md) ---------------------------------
# VMR_FUZZ: a clang build whose code carries libFuzzer's coverage hooks and the
# sanitizers; tests/fuzz then builds the fuzz_* targets.
option(VMR_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)
if(VMR_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VMR_FUZZ=ON needs clang: CC=clang cmake -S . -B build-fuzz -DVMR_FUZZ=ON")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
# --- end fuzzing ---------------------------------------------------------------

# Two libraries (docs/architecture.md, "Layers and libraries"):
#   libvmrheo         the core: simulation, protocols, observables, state files,
#                     VTP and CSV; needs qhull, GSL, zlib and libm only
#   libvmrheo_output  plots (PLplot), pictures (cairo), HDF5 trajectories; on top
#                     of the core
# Every other src/*.c file is core.
set(VMR_OUTPUT_SOURCES ${CMAKE_SOURCE_DIR}/src/plot.c ${CMAKE_SOURCE_DIR}/src/picture.c
  ${CMAKE_SOURCE_DIR}/src/export_hdf5.c)
file(GLOB VMR_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.c)
list(REMOVE_ITEM VMR_LIB_SOURCES ${VMR_OUTPUT_SOURCES})
foreach(t vmrheo_obj vmrheo_output_obj)
  if(t STREQUAL "vmrheo_obj")
    add_library(${t} OBJECT ${VMR_LIB_SOURCES})
  else()
    add_library(${t} OBJECT ${VMR_OUTPUT_SOURCES})
  endif()
  set_target_properties(${t} PROPERTIES POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET hidden)
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_include_directories(${t} PRIVATE ${CMAKE_SOURCE_DIR}/src ${RANDOM123_INCLUDE_DIR})
  target_compile_options(${t} PRIVATE ${VMR_FP_FLAGS} ${VMR_WARN_FLAGS} -O3)
  target_compile_definitions(${t} PRIVATE VMR_VERSION_STRING="${PROJECT_VERSION}")
endforeach()
# the step's worker threads (src/parallel.c): POSIX threads, in glibc itself
set(THREADS_PREFER_PTHREAD_FLAG ON)
find_package(Threads REQUIRED)
set(VMR_CORE_LIBS PkgConfig::QHULL PkgConfig::GSL PkgConfig::ZLIB PkgConfig::CJSON Threads::Threads m)
target_link_libraries(vmrheo_obj PRIVATE ${VMR_CORE_LIBS})
target_link_libraries(vmrheo_output_obj PRIVATE ${VMR_OUTPUT_BACKENDS})
target_compile_definitions(vmrheo_output_obj PRIVATE VMR_HAVE_PLPLOT=${VMR_HAVE_PLPLOT}
  VMR_HAVE_CAIRO=${VMR_HAVE_CAIRO} VMR_HAVE_HDF5=${VMR_HAVE_HDF5})

add_library(vmrheo SHARED $<TARGET_OBJECTS:vmrheo_obj>)
add_library(vmrheo_output SHARED $<TARGET_OBJECTS:vmrheo_output_obj>)
# static twins (tests and tools that call internal functions link these);
# vmrheo_static is both, as before the split
add_library(vmrheo_core_static STATIC $<TARGET_OBJECTS:vmrheo_obj>)
add_library(vmrheo_output_static STATIC $<TARGET_OBJECTS:vmrheo_output_obj>)
add_library(vmrheo_static INTERFACE)
set_target_properties(vmrheo_core_static PROPERTIES OUTPUT_NAME vmrheo EXPORT_NAME core_static)
set_target_properties(vmrheo_output_static PROPERTIES OUTPUT_NAME vmrheo_output EXPORT_NAME output_static)
set_target_properties(vmrheo PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
set_target_properties(vmrheo_output PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME output INSTALL_RPATH "$ORIGIN")
foreach(t vmrheo vmrheo_output vmrheo_core_static vmrheo_output_static)
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
target_link_libraries(vmrheo PRIVATE ${VMR_CORE_LIBS})
target_link_libraries(vmrheo_output PUBLIC vmrheo PRIVATE ${VMR_OUTPUT_BACKENDS})
target_link_libraries(vmrheo_core_static PUBLIC ${VMR_CORE_LIBS})
target_link_libraries(vmrheo_output_static PUBLIC vmrheo_core_static ${VMR_OUTPUT_BACKENDS})
target_link_libraries(vmrheo_static INTERFACE vmrheo_output_static vmrheo_core_static)
# the file the shell tests read to know which backends this build has
file(WRITE ${CMAKE_BINARY_DIR}/vmrheo-build.env
  "VMR_WITH_PLPLOT=${VMR_WITH_PLPLOT}\nVMR_WITH_CAIRO=${VMR_WITH_CAIRO}\nVMR_WITH_HDF5=${VMR_WITH_HDF5}\n")

file(GLOB VMR_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cli/*.c)
add_executable(vmrheo_cli ${VMR_CLI_SOURCES})
set_target_properties(vmrheo_cli PROPERTIES OUTPUT_NAME vmrheo INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
# the program sees only the public headers (and its own) and links the shared libraries
target_include_directories(vmrheo_cli PRIVATE ${CMAKE_SOURCE_DIR}/cli)
target_compile_options(vmrheo_cli PRIVATE ${VMR_FP_FLAGS} ${VMR_WARN_FLAGS} -O2)
target_link_libraries(vmrheo_cli PRIVATE vmrheo vmrheo_output PkgConfig::INIH PkgConfig::CJSON
  PkgConfig::ZLIB m)
target_compile_definitions(vmrheo_cli PRIVATE VMR_VERSION_STRING="${PROJECT_VERSION}")
if(VMR_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    target_link_libraries(vmrheo_cli PRIVATE MPI::MPI_C)
    target_compile_definitions(vmrheo_cli PRIVATE VMR_HAVE_MPI=1)
    set(VMR_HAVE_MPI ON)
  else()
    message(WARNING "MPI not found: vmrheo sweep runs on the local pool only")
  endif()
endif()

add_executable(vmr_bench bench/bench_step.c)
target_include_directories(vmr_bench PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_compile_options(vmr_bench PRIVATE ${VMR_FP_FLAGS} -O2)
target_link_libraries(vmr_bench PRIVATE vmrheo_core_static)
# the core's effective clock (cycles per vertex-step without hardware counters)
add_executable(vmr_clock bench/clock_ghz.c)
target_compile_options(vmr_clock PRIVATE -O2)
add_executable(vmr_core_latency bench/core_latency.c)
target_compile_options(vmr_core_latency PRIVATE -O2)
target_link_libraries(vmr_core_latency PRIVATE Threads::Threads)
# the noise's cost per Gaussian against GSL's generators
add_executable(vmr_gauss_bench bench/gauss_bench.c)
target_include_directories(vmr_gauss_bench PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_compile_options(vmr_gauss_bench PRIVATE ${VMR_FP_FLAGS} -O2)
target_link_libraries(vmr_gauss_bench PRIVATE vmrheo_core_static PkgConfig::GSL)
# the cost of the boundary data that two threads on one tissue share
add_executable(vmr_boundary_share bench/boundary_share.c)
target_compile_options(vmr_boundary_share PRIVATE -O2)
target_link_libraries(vmr_boundary_share PRIVATE vmrheo_core_static Threads::Threads)

# Every examples/*.c is a program on the installed API (tests/cli_examples.sh
# builds them again against an installed copy): vmr_example_NAME, linked with
# the shared core, and with libvmrheo_output when it includes an output header
# (plot.h, picture.h, trajectory.h) or says "vmrheo-link: output".
file(GLOB VMR_EXAMPLES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/examples/*.c)
foreach(ex ${VMR_EXAMPLES})
  get_filename_component(name ${ex} NAME_WE)
  if(name STREQUAL "shear_api")
    set(name shear) # the name docs/install.md gives
  endif()
  add_executable(vmr_example_${name} ${ex})
  file(STRINGS ${ex} vmr_ex_output REGEX "vmrheo-link: output|#include [<\"]vmrheo/(plot|picture|trajectory)\\.h")
  if(vmr_ex_output)
    target_link_libraries(vmr_example_${name} PRIVATE vmrheo_output vmrheo m)
  else()
    target_link_libraries(vmr_example_${name} PRIVATE vmrheo m)
  endif()
endforeach()

# --- Python: the extension vmrheo._core (python/, docs/python.md) ------------
# On by default when CMake finds the development files and NumPy of the
# interpreter (/usr/bin/python3, Debian's, unless -DPython3_EXECUTABLE=...).
# The module links the static core (self-contained, no rpath) and lands with
# the package's .py files in BUILD/python/vmrheo: PYTHONPATH=BUILD/python.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
# (off by default in sanitizer and fuzzing builds: an instrumented module does
# not load into the uninstrumented interpreter)
if(Python3_Development.Module_FOUND AND Python3_NumPy_FOUND AND NOT VMR_SANITIZE AND NOT VMR_FUZZ)
  set(VMR_DEFAULT_PYTHON ON)
else()
  set(VMR_DEFAULT_PYTHON OFF)
endif()
option(VMR_WITH_PYTHON "The Python extension vmrheo._core (python/)" ${VMR_DEFAULT_PYTHON})
if(VMR_WITH_PYTHON)
  if(NOT Python3_Development.Module_FOUND OR NOT Python3_NumPy_FOUND)
    message(FATAL_ERROR "VMR_WITH_PYTHON=ON but no Python development files and NumPy for ${Python3_EXECUTABLE}: "
      "apt-get install python3-dev python3-numpy, or pass -DVMR_WITH_PYTHON=OFF")
  endif()
  Python3_add_library(vmrheo_python MODULE WITH_SOABI ${CMAKE_SOURCE_DIR}/python/vmrheo/_core.c)
  set_target_properties(vmrheo_python PROPERTIES OUTPUT_NAME _core
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/vmrheo C_VISIBILITY_PRESET hidden)
  target_compile_options(vmrheo_python PRIVATE ${VMR_FP_FLAGS} ${VMR_WARN_FLAGS} -O2)
  target_link_libraries(vmrheo_python PRIVATE vmrheo_core_static Python3::NumPy PkgConfig::INIH)
  target_link_options(vmrheo_python PRIVATE -Wl,--exclude-libs,ALL)
  add_custom_target(vmrheo_python_files ALL
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_SOURCE_DIR}/python/vmrheo ${CMAKE_BINARY_DIR}/python/vmrheo
    COMMENT "vmrheo Python package into ${CMAKE_BINARY_DIR}/python")
  add_custom_target(python DEPENDS vmrheo_python vmrheo_python_files)
  message(STATUS "vmrheo Python extension: ${Python3_EXECUTABLE} (${Python3_VERSION}, NumPy ${Python3_NumPy_VERSION})")
else()
  message(STATUS "vmrheo Python extension: off")
endif()
# --- end Python ----------------------------------------------------------------

# Install: libraries, headers, pkg-config and CMake package config.
install(TARGETS vmrheo vmrheo_output vmrheo_core_static vmrheo_output_static vmrheo_static vmrheo_cli
  EXPORT vmrheoTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/vmrheo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# prefix relative to the .pc file, so that `cmake --install --prefix P` works
file(RELATIVE_PATH VMR_PC_REL "/x/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/x")
configure_file(cmake/vmrheo.pc.in ${CMAKE_BINARY_DIR}/vmrheo.pc @ONLY)
configure_file(cmake/vmrheo-output.pc.in ${CMAKE_BINARY_DIR}/vmrheo-output.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/vmrheo.pc ${CMAKE_BINARY_DIR}/vmrheo-output.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(EXPORT vmrheoTargets NAMESPACE vmrheo:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vmrheo)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/vmrheoConfig.cmake.in ${CMAKE_BINARY_DIR}/vmrheoConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vmrheo)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/vmrheoConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/vmrheoConfig.cmake ${CMAKE_BINARY_DIR}/vmrheoConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vmrheo)

if(VMR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# --- fuzzing: libFuzzer targets (VMR_FUZZ) and their smoke tests (VMR_BUILD_TESTS) ---
if(VMR_FUZZ OR VMR_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()
# --- end fuzzing ---------------------------------------------------------------
