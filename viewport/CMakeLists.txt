# The OpenGL viewport (issue 9): OpenSubdiv preview meshes, the heightfield/BTF renderer,
# OpenColorIO display transforms, offscreen rendering and the Qt widget that hosts them.
#
# Debian 12 packaging: OpenSubdiv's CMake config names static libraries Debian does not ship,
# and OpenColorIO's config sits where find_package does not look; find both by hand.
find_library(OSD_CPU osdCPU REQUIRED)
find_path(OSD_INCLUDE opensubdiv/far/topologyRefiner.h REQUIRED)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)

# The shipped OCIO config is compiled in, so the viewport finds it wherever it is installed.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/ocio/config.ocio MG_OCIO_CONFIG_TEXT)
configure_file(ocio/shipped_config.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/shipped_config.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/ocio/config.ocio)

add_library(mesograph_viewport STATIC
  mesh.cpp subdivision.cpp camera.cpp shading.cpp ocio_display.cpp material.cpp renderer.cpp
  offscreen.cpp viewport_widget.cpp ${CMAKE_CURRENT_BINARY_DIR}/shipped_config.cpp)
target_include_directories(mesograph_viewport PUBLIC ${MG_SOURCE_DIR})
target_include_directories(mesograph_viewport SYSTEM PRIVATE ${OSD_INCLUDE})
target_link_libraries(mesograph_viewport
  PUBLIC mesograph_graph Qt6::Gui Qt6::OpenGL Qt6::OpenGLWidgets
  PRIVATE ${OSD_CPU} PkgConfig::OCIO)
