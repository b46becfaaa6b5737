# Fuzz targets of the file readers (README.md here, docs/reliability.md).
#   VMR_FUZZ=ON (clang):   fuzz_state, fuzz_config, fuzz_csv linked with libFuzzer
#   VMR_BUILD_TESTS=ON:    fuzz_replay_* (the same targets under replay.c) and the
#                          ctest smoke tests fuzz_smoke_* over the committed corpora
set(VMR_FUZZ_NAMES state config csv)
# mutations of the corpus per smoke test (a second or less each in a Release build)
set(VMR_FUZZ_SMOKE_ITERATIONS_state 60000)
set(VMR_FUZZ_SMOKE_ITERATIONS_config 6000)
set(VMR_FUZZ_SMOKE_ITERATIONS_csv 3000)

function(vmr_fuzz_exe exe target)
  add_executable(${exe} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${target}.c ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_common.c
    ${CMAKE_SOURCE_DIR}/cli/config.c ${CMAKE_SOURCE_DIR}/cli/messages.c ${ARGN})
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/cli ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(${exe} PRIVATE ${VMR_FP_FLAGS} ${VMR_WARN_FLAGS} -O2)
  target_link_libraries(${exe} PRIVATE vmrheo_static PkgConfig::INIH PkgConfig::CJSON m)
endfunction()

foreach(t ${VMR_FUZZ_NAMES})
  if(VMR_FUZZ)
    vmr_fuzz_exe(fuzz_${t} ${t})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endif()
  if(VMR_BUILD_TESTS)
    vmr_fuzz_exe(fuzz_replay_${t} ${t} ${CMAKE_CURRENT_SOURCE_DIR}/replay.c)
    add_test(NAME fuzz_smoke_${t}
      COMMAND fuzz_replay_${t} -n ${VMR_FUZZ_SMOKE_ITERATIONS_${t}} -s 1 -t 60
              -o ${CMAKE_CURRENT_BINARY_DIR}/fuzz_smoke_${t}.crash ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
    set_tests_properties(fuzz_smoke_${t} PROPERTIES TIMEOUT 300)
  endif()
endforeach()
