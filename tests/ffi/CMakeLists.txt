# Tests of the C ABI from C, C++ and Python (ctypes), against what the
# command line makes of the same files.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(SHREC_VALGRIND valgrind)

set(data "${CMAKE_CURRENT_BINARY_DIR}/data")

# Volumes from `shrec gen` and the command line's own extraction of them.
add_test(NAME ffi_data
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/make_data.sh" "${SHREC_CLI}" "${data}")
set_tests_properties(ffi_data PROPERTIES FIXTURES_SETUP ffi_data)

add_executable(shrec_test_c test_c.c)
target_link_libraries(shrec_test_c PRIVATE shrec::ffi_shared)
set_target_properties(shrec_test_c PROPERTIES C_STANDARD 99 BUILD_RPATH "${SHREC_RUST_OUT}")
target_compile_options(shrec_test_c PRIVATE -Wall -Wextra -Werror -pedantic)
add_test(NAME ffi_c COMMAND shrec_test_c "${data}/flange-ct.nrrd" "${data}/flange-ct-cli.json")

add_executable(shrec_test_cxx test_cxx.cpp)
target_link_libraries(shrec_test_cxx PRIVATE shrec::ffi)
target_compile_options(shrec_test_cxx PRIVATE -Wall -Wextra)
add_test(NAME ffi_cxx COMMAND shrec_test_cxx
  "${data}/twocubes.nrrd" "${data}/twocubes-grad.nrrd" "${data}/twocubes-cli.json")

add_test(NAME ffi_python
  COMMAND ${CMAKE_COMMAND} -E env SHREC_FFI_LIB=${SHREC_FFI_SHARED} SHREC_CLI=${SHREC_CLI} PYTHONDONTWRITEBYTECODE=1
          SHREC_FFI_DATA=${data}
          ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_ctypes.py")

# A host-style plugin library, with and without --exclude-libs.
add_library(shrec_host_plugin SHARED host_plugin.cpp)
target_link_libraries(shrec_host_plugin PRIVATE shrec::ffi)
set_target_properties(shrec_host_plugin PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
add_library(shrec_host_plugin_exporting SHARED host_plugin.cpp)
target_include_directories(shrec_host_plugin_exporting PRIVATE ${SHREC_FFI_INCLUDES})
target_link_libraries(shrec_host_plugin_exporting PRIVATE
  "${SHREC_FFI_STATIC}" Threads::Threads ${CMAKE_DL_LIBS} m)
add_dependencies(shrec_host_plugin_exporting shrec_rust)
set_target_properties(shrec_host_plugin_exporting PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
add_test(NAME ffi_exports
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/check_exports.sh"
          $<TARGET_FILE:shrec_host_plugin> $<TARGET_FILE:shrec_host_plugin_exporting>)

# Memory checks: the C, C++ and ctypes tests under valgrind's memcheck; a leak
# or an invalid access whose stack passes through our code fails them.
if(SHREC_VALGRIND)
  add_test(NAME ffi_cxx_memcheck
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/memcheck.sh" "${SHREC_VALGRIND}"
            $<TARGET_FILE:shrec_test_cxx>
            "${data}/small.nrrd" "${data}/small-grad.nrrd" "${data}/small-cli.json")
  # The C test, every error path of the C ABI among its checks, on a
  # coarser CT.
  add_test(NAME ffi_c_memcheck
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/memcheck.sh" "${SHREC_VALGRIND}"
            $<TARGET_FILE:shrec_test_c> "${data}/small-ct.nrrd" "${data}/small-ct-cli.json")
  # The whole ctypes suite under memcheck (about a minute).
  add_test(NAME ffi_python_memcheck
    COMMAND ${CMAKE_COMMAND} -E env SHREC_FFI_LIB=${SHREC_FFI_SHARED} SHREC_CLI=${SHREC_CLI} PYTHONDONTWRITEBYTECODE=1
            SHREC_FFI_DATA=${data} PYTHONMALLOC=malloc
            bash "${CMAKE_CURRENT_SOURCE_DIR}/memcheck.sh" "${SHREC_VALGRIND}"
            ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
            "${CMAKE_CURRENT_SOURCE_DIR}/test_ctypes.py")
  set_tests_properties(ffi_c_memcheck ffi_cxx_memcheck ffi_python_memcheck PROPERTIES TIMEOUT 900)
  add_executable(shrec_leak_control leak_control.c)
  target_link_libraries(shrec_leak_control PRIVATE shrec::ffi_shared)
  set_target_properties(shrec_leak_control PROPERTIES BUILD_RPATH "${SHREC_RUST_OUT}")
  add_test(NAME ffi_memcheck_control
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/memcheck.sh" "${SHREC_VALGRIND}"
            $<TARGET_FILE:shrec_leak_control>)
  set_tests_properties(ffi_memcheck_control PROPERTIES WILL_FAIL TRUE)
else()
  message(WARNING "valgrind not found: the FFI memory checks are not run")
endif()

set_tests_properties(ffi_c ffi_cxx ffi_python PROPERTIES FIXTURES_REQUIRED ffi_data)
if(SHREC_VALGRIND)
  set_tests_properties(ffi_c_memcheck ffi_cxx_memcheck ffi_python_memcheck PROPERTIES FIXTURES_REQUIRED ffi_data)
endif()
