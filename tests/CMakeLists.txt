pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)
# Tests that need an output backend (docs/architecture.md, "Layers and
# libraries"): in a build without it they are not built and show as "Not Run
# (Disabled)". Append the name of a new test that needs one.
set(VMR_TESTS_NEED_PLPLOT test_plot cli_oscillate cli_plot cli_model cli_kill_trials cli_paper cli_active_examples cli_observe cli_valgrind cli_commands)
set(VMR_TESTS_NEED_CAIRO test_picture cli_observe cli_paper cli_outdir cli_valgrind)
set(VMR_TESTS_NEED_HDF5 cli_observe cli_input cli_outdir cli_valgrind)
# the backends test `name` needs that this build left out, in var
function(vmr_test_missing name var)
  set(missing)
  foreach(b PLPLOT CAIRO HDF5)
    if(NOT VMR_WITH_${b} AND name IN_LIST VMR_TESTS_NEED_${b})
      list(APPEND missing ${b})
    endif()
  endforeach()
  set(${var} "${missing}" PARENT_SCOPE)
endfunction()
function(vmr_test_disabled name missing)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -E echo "${name}: needs ${missing}")
  set_tests_properties(${name} PROPERTIES DISABLED TRUE)
endfunction()

file(GLOB VMR_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${VMR_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  vmr_test_missing(${name} missing)
  if(missing)
    vmr_test_disabled(${name} "${missing}")
    continue()
  endif()
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/testutil.c)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR} ${RANDOM123_INCLUDE_DIR})
  target_compile_options(${name} PRIVATE ${VMR_FP_FLAGS} -O2 -Wall)
  target_link_libraries(${name} PRIVATE vmrheo_static PkgConfig::CMOCKA m)
  target_compile_definitions(${name} PRIVATE VMR_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    VMR_BINARY_DIR="${CMAKE_BINARY_DIR}" VMR_CLI="$<TARGET_FILE:vmrheo_cli>"
    VMR_HAVE_PLPLOT=${VMR_HAVE_PLPLOT} VMR_HAVE_CAIRO=${VMR_HAVE_CAIRO} VMR_HAVE_HDF5=${VMR_HAVE_HDF5})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout")
endforeach()
# Shell-level tests of the CLI and the build.
file(GLOB VMR_SH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli_*.sh)
foreach(sh ${VMR_SH_TESTS})
  get_filename_component(name ${sh} NAME_WE)
  vmr_test_missing(${name} missing)
  if(missing)
    vmr_test_disabled(${name} "${missing}")
    continue()
  endif()
  add_test(NAME ${name} COMMAND bash ${sh} $<TARGET_FILE:vmrheo_cli> ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
endforeach()

# --- Python tests (tests/python/test_*.py, pytest over BUILD/python) -----------
file(GLOB VMR_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
foreach(py ${VMR_PY_TESTS})
  get_filename_component(name ${py} NAME_WE)
  if(NOT VMR_WITH_PYTHON)
    vmr_test_disabled(python_${name} "the Python extension (VMR_WITH_PYTHON)")
    continue()
  endif()
  add_test(NAME python_${name} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${py})
  set_tests_properties(python_${name} PROPERTIES ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;VMR_CLI=$<TARGET_FILE:vmrheo_cli>;VMR_SOURCE_DIR=${CMAKE_SOURCE_DIR};VMR_BINARY_DIR=${CMAKE_BINARY_DIR}")
endforeach()
# --- end Python tests ----------------------------------------------------------

# --- Python readers, plots and examples (issue 15, pure-Python layer) -----------
# tests/python/test_io.py, test_plot.py, test_examples.py and test_notebook.py are
# registered by the glob above (python_test_*); they run the CLI into a temporary
# directory (tests/python/cli_outputs.py), the four figure scripts at the smoke
# scale and the tutorial notebook through nbconvert (python3-nbconvert, ipykernel).
if(VMR_WITH_PYTHON)
  set_tests_properties(python_test_io python_test_plot python_test_examples python_test_notebook
    PROPERTIES TIMEOUT 300)
endif()
# --- end Python readers, plots and examples --------------------------------------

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
# written by hand (docs/architecture.md, "The program").
