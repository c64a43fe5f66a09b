# The MeshLab filter plugin, built against the headers of Debian's MeshLab
# 2020.09 source package (scripts/meshlab-source.sh) and its installed
# libmeshlab-common.so (../shared/spec/hosts.md).
set(ml "${SHREC_MESHLAB_SOURCE}")
find_package(Qt5 COMPONENTS Core Gui Widgets OpenGL Xml REQUIRED)
find_package(GLEW REQUIRED)
find_library(SHREC_MESHLAB_COMMON meshlab-common
  PATHS /usr/lib/x86_64-linux-gnu/meshlab NO_DEFAULT_PATH REQUIRED)
# vcglib includes Eigen as "../../eigenlib/...": Debian strips the bundled
# copy, so the source tree's eigenlib points at Debian's Eigen.
if (NOT EXISTS "${ml}/vcglib/eigenlib")
  file(CREATE_LINK /usr/include/eigen3 "${ml}/vcglib/eigenlib" SYMBOLIC)
endif ()

add_library(filter_shrec MODULE filter_shrec.cpp filter_shrec.h)
set_target_properties(filter_shrec PROPERTIES
  AUTOMOC ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/meshlab")
target_include_directories(filter_shrec PRIVATE "${ml}/src" "${ml}/vcglib" /usr/include/eigen3)
target_compile_definitions(filter_shrec PRIVATE MESHLAB_SCALAR=float)
target_link_libraries(filter_shrec PRIVATE shrec::ffi Qt5::Core Qt5::Gui Qt5::Widgets Qt5::OpenGL
  Qt5::Xml GLEW::GLEW "${SHREC_MESHLAB_COMMON}")
install(TARGETS filter_shrec LIBRARY DESTINATION lib/x86_64-linux-gnu/meshlab/plugins)

# A private prefix for tests: MeshLab finds plugins only beside its binary.
set(prefix "${CMAKE_BINARY_DIR}/meshlab-prefix")
set(plugins "${prefix}/lib/x86_64-linux-gnu/meshlab/plugins")
add_custom_command(TARGET filter_shrec POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E make_directory "${prefix}/bin" "${plugins}"
  COMMAND ${CMAKE_COMMAND} -E copy /usr/bin/meshlabserver "${prefix}/bin/meshlabserver"
  COMMAND ${CMAKE_COMMAND} -E create_symlink "${SHREC_MESHLAB_COMMON}"
          "${prefix}/lib/x86_64-linux-gnu/meshlab/libmeshlab-common.so"
  COMMAND ${CMAKE_COMMAND} -E create_symlink /usr/lib/x86_64-linux-gnu/meshlab/plugins/libio_base.so
          "${plugins}/libio_base.so"
  COMMAND ${CMAKE_COMMAND} -E create_symlink
          /usr/lib/x86_64-linux-gnu/meshlab/plugins/libfilter_meshing.so
          "${plugins}/libfilter_meshing.so"
  COMMAND ${CMAKE_COMMAND} -E create_symlink
          /usr/lib/x86_64-linux-gnu/meshlab/plugins/libfilter_sampling.so
          "${plugins}/libfilter_sampling.so"
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:filter_shrec> "${plugins}/"
  COMMENT "MeshLab test prefix in ${prefix}")
set(SHREC_MESHLAB_PREFIX "${prefix}" PARENT_SCOPE)
