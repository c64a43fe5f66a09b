# Builds the Rust libraries once through cargo and the C/C++ tests and hosts
# on top of them; `ctest` runs the host-side tests.
#
#   cmake -S . -B build && cmake --build build && ctest --test-dir build
cmake_minimum_required(VERSION 3.19)
project(shrec C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(Threads REQUIRED)
enable_testing()

# One cargo target directory for every host, so Rust is compiled once.
set(SHREC_CARGO_TARGET_DIR "${CMAKE_CURRENT_SOURCE_DIR}/target" CACHE PATH
    "cargo target directory shared by the Rust libraries of every host")
find_program(SHREC_CARGO cargo HINTS "$ENV{HOME}/.cargo/bin" REQUIRED)
set(SHREC_RUST_OUT "${SHREC_CARGO_TARGET_DIR}/release")
set(SHREC_FFI_STATIC "${SHREC_RUST_OUT}/libshrec_ffi.a")
set(SHREC_FFI_SHARED "${SHREC_RUST_OUT}/libshrec_ffi.so")
set(SHREC_CLI "${SHREC_RUST_OUT}/shrec")

# Always run: cargo itself knows whether anything changed.
add_custom_target(shrec_rust ALL
  COMMAND ${CMAKE_COMMAND} -E env CARGO_TARGET_DIR=${SHREC_CARGO_TARGET_DIR}
          ${SHREC_CARGO} build --release -p shrec-ffi -p shrec-cli
  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
  BYPRODUCTS "${SHREC_FFI_STATIC}" "${SHREC_FFI_SHARED}" "${SHREC_CLI}"
  COMMENT "cargo build --release -p shrec-ffi -p shrec-cli"
  USES_TERMINAL)

set(SHREC_FFI_INCLUDES
  "${CMAKE_CURRENT_SOURCE_DIR}/rust_core/shrec-ffi/include"  # shrec.h, shrec/shrec.hpp
  "${CMAKE_CURRENT_SOURCE_DIR}/rust_core"                    # shrec-ffi/include/shrec/progress.h
  "${SHREC_CARGO_TARGET_DIR}/cxxbridge")                     # rust/cxx.h, shrec-ffi/src/bridge.rs.h

# shrec::ffi: the staticlib, for C++ host plugins. --exclude-libs keeps the
# archive's symbols (Rust's std among them) out of the plugin's dynamic
# symbol table, so two Rust libraries in one host process cannot clash.
add_library(shrec::ffi STATIC IMPORTED GLOBAL)
set_target_properties(shrec::ffi PROPERTIES
  IMPORTED_LOCATION "${SHREC_FFI_STATIC}"
  INTERFACE_INCLUDE_DIRECTORIES "${SHREC_FFI_INCLUDES}"
  INTERFACE_LINK_LIBRARIES "Threads::Threads;${CMAKE_DL_LIBS};m"
  INTERFACE_LINK_OPTIONS "LINKER:--exclude-libs,libshrec_ffi.a")
add_dependencies(shrec::ffi shrec_rust)

# shrec::ffi_shared: the cdylib, for C programs and ctypes.
add_library(shrec::ffi_shared SHARED IMPORTED GLOBAL)
set_target_properties(shrec::ffi_shared PROPERTIES
  IMPORTED_LOCATION "${SHREC_FFI_SHARED}"
  IMPORTED_NO_SONAME ON
  INTERFACE_INCLUDE_DIRECTORIES "${SHREC_FFI_INCLUDES}")
add_dependencies(shrec::ffi_shared shrec_rust)

# The VTK filter and ParaView plugin, against ParaView's own VTK.
option(SHREC_BUILD_VTK "Build the VTK filter and the ParaView plugin (needs paraview-dev)" ON)
option(SHREC_REQUIRE_HOSTS "Fail when ParaView or Blender is not found, rather than skip their parts" OFF)
if (SHREC_BUILD_VTK)
  if (SHREC_REQUIRE_HOSTS)
    find_package(ParaView 5.11 REQUIRED)
  else ()
    find_package(ParaView 5.11 QUIET)
  endif ()
  if (ParaView_FOUND)
    add_subdirectory(vtk_filter)
  else ()
    message(WARNING "ParaView 5.11 not found: the VTK filter and ParaView plugin are not built")
    set(SHREC_BUILD_VTK OFF)
  endif ()
endif ()

# The MeshLab plugin, against Debian's MeshLab 2020.09 source headers.
set(SHREC_MESHLAB_SOURCE "${CMAKE_CURRENT_SOURCE_DIR}/target/meshlab-src" CACHE PATH
    "MeshLab 2020.09 source package (scripts/meshlab-source.sh)")
if (EXISTS "${SHREC_MESHLAB_SOURCE}/src/common/interfaces.h"
    AND EXISTS /usr/lib/x86_64-linux-gnu/meshlab/libmeshlab-common.so)
  add_subdirectory(meshlab_plugin)
  set(SHREC_BUILD_MESHLAB ON)
elseif (SHREC_REQUIRE_HOSTS)
  message(FATAL_ERROR "MeshLab's source (${SHREC_MESHLAB_SOURCE}) or libmeshlab-common.so is missing")
else ()
  message(WARNING "MeshLab's source or library is missing: the MeshLab plugin is not built")
  set(SHREC_BUILD_MESHLAB OFF)
endif ()

# The Blender add-on's zip (Blender itself is needed only by its test).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_subdirectory(blender_addon)
if (SHREC_REQUIRE_HOSTS)
  find_program(SHREC_BLENDER_FOUND blender REQUIRED)
else ()
  find_program(SHREC_BLENDER_FOUND blender)
endif ()
option(SHREC_TEST_BLENDER "Run the Blender add-on's test" ON)

add_subdirectory(tests)
