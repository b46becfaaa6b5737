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
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)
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

file(GLOB VMR_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.c)
add_library(vmrheo_obj OBJECT ${VMR_LIB_SOURCES})
set_target_properties(vmrheo_obj PROPERTIES POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET hidden)
target_include_directories(vmrheo_obj PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(vmrheo_obj PRIVATE ${CMAKE_SOURCE_DIR}/src ${RANDOM123_INCLUDE_DIR})
target_compile_options(vmrheo_obj PRIVATE ${VMR_FP_FLAGS} ${VMR_WARN_FLAGS} -O3)
target_compile_definitions(vmrheo_obj PRIVATE VMR_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(vmrheo_obj PRIVATE PkgConfig::QHULL PkgConfig::GSL PkgConfig::ZLIB
  PkgConfig::CAIRO PkgConfig::PLPLOT PkgConfig::HDF5 PkgConfig::CJSON)

set(VMR_PRIVATE_LIBS PkgConfig::QHULL PkgConfig::GSL PkgConfig::ZLIB PkgConfig::CAIRO PkgConfig::PLPLOT
  PkgConfig::HDF5 PkgConfig::CJSON m)
add_library(vmrheo SHARED $<TARGET_OBJECTS:vmrheo_obj>)
add_library(vmrheo_static STATIC $<TARGET_OBJECTS:vmrheo_obj>)
set_target_properties(vmrheo_static PROPERTIES OUTPUT_NAME vmrheo)
set_target_properties(vmrheo PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
foreach(t vmrheo vmrheo_static)
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
target_link_libraries(vmrheo PRIVATE ${VMR_PRIVATE_LIBS})
target_link_libraries(vmrheo_static PUBLIC ${VMR_PRIVATE_LIBS})

file(GLOB VMR_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cli/*.c)
add_executable(vmrheo_cli ${VMR_CLI_SOURCES})
set_target_properties(vmrheo_cli PROPERTIES OUTPUT_NAME vmrheo)
# the program sees only the public headers (and its own)
target_include_directories(vmrheo_cli PRIVATE ${CMAKE_SOURCE_DIR}/cli)
target_compile_options(vmrheo_cli PRIVATE ${VMR_FP_FLAGS} ${VMR_WARN_FLAGS} -O2)
target_link_libraries(vmrheo_cli PRIVATE vmrheo_static PkgConfig::INIH PkgConfig::CJSON)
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
target_link_libraries(vmr_bench PRIVATE vmrheo_static)

add_executable(vmr_example_shear examples/shear_api.c)
target_link_libraries(vmr_example_shear PRIVATE vmrheo_static)
# one program per protocol (vmrheo/prepare.h, segment.h, point.h, flowcurve.h)
foreach(ex prepare segment steady_point flowcurve)
  add_executable(vmr_example_${ex} examples/${ex}.c)
  target_link_libraries(vmr_example_${ex} PRIVATE vmrheo_static)
endforeach()
add_executable(vmr_example_fit_pipeline examples/fit_pipeline.c)
target_link_libraries(vmr_example_fit_pipeline PRIVATE vmrheo_static)

# Install: library, headers, pkg-config and CMake package config.
install(TARGETS vmrheo vmrheo_static vmrheo_cli EXPORT vmrheoTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/vmrheo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# prefix relative to the .pc file, so that `cmake --install --prefix P` works
file(RELATIVE_PATH VMR_PC_REL "/x/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/x")
configure_file(cmake/vmrheo.pc.in ${CMAKE_BINARY_DIR}/vmrheo.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/vmrheo.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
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
