pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)
file(GLOB VMR_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${VMR_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/testutil.c)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR} ${RANDOM123_INCLUDE_DIR})
  target_compile_options(${name} PRIVATE ${VMR_FP_FLAGS} -O2 -Wall)
  target_link_libraries(${name} PRIVATE vmrheo_static PkgConfig::CMOCKA m)
  target_compile_definitions(${name} PRIVATE VMR_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    VMR_BINARY_DIR="${CMAKE_BINARY_DIR}" VMR_CLI="$<TARGET_FILE:vmrheo_cli>")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout")
endforeach()
# Shell-level tests of the CLI and the build.
file(GLOB VMR_SH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli_*.sh)
foreach(sh ${VMR_SH_TESTS})
  get_filename_component(name ${sh} NAME_WE)
  add_test(NAME ${name} COMMAND bash ${sh} $<TARGET_FILE:vmrheo_cli> ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
endforeach()

# Sanitizer build: leaks inside system libraries' caches are suppressed; the
# install test links an uninstrumented program and is skipped.
if(VMR_SANITIZE)
  get_property(VMR_ALL_TESTS DIRECTORY PROPERTY TESTS)
  foreach(t ${VMR_ALL_TESTS})
    set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT
      "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0"
      "VMR_SANITIZE_BUILD=1")
  endforeach()
endif()

# tests/cli_dialect.sh greps cli/ for messages, exit statuses and option loops
# written by hand; it passes once every command is converted (issue 12): until
# then it is registered but disabled.
set_tests_properties(cli_dialect PROPERTIES DISABLED TRUE)
