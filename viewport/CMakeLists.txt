# The 3D viewport (issue 9), in two libraries:
#   mesograph_viewport_core  no GL, no Qt Gui: OpenSubdiv preview meshes, camera, shading
#                            models (heightfield, BTF), the CPU renderer and OpenColorIO on the
#                            CPU. Linked by mesograph-cli (`render`), so it is always built.
#   mesograph_viewport       (MG_BUILD_GUI) the OpenGL renderer, materials, offscreen
#                            rendering and the Qt widget, on top of the core.
#
# Debian 12 packaging: OpenSubdiv's CMake config names static libraries Debian does not ship,
# and OpenColorIO's config sits where find_package does not look; find both by hand.
find_library(OSD_CPU osdCPU REQUIRED)
find_path(OSD_INCLUDE opensubdiv/far/topologyRefiner.h REQUIRED)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
find_package(Eigen3 REQUIRED NO_MODULE)

# The shipped OCIO config is compiled in, so the viewport finds it wherever it is installed.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/ocio/config.ocio MG_OCIO_CONFIG_TEXT)
configure_file(ocio/shipped_config.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/shipped_config.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/ocio/config.ocio)

add_library(mesograph_viewport_core STATIC
  mesh.cpp subdivision.cpp camera.cpp shading.cpp ocio_display.cpp btf_shading.cpp
  cpu_render.cpp ${CMAKE_CURRENT_BINARY_DIR}/shipped_config.cpp)
target_include_directories(mesograph_viewport_core PUBLIC ${MG_SOURCE_DIR})
target_include_directories(mesograph_viewport_core SYSTEM PRIVATE ${OSD_INCLUDE})
target_link_libraries(mesograph_viewport_core
  PUBLIC mesograph_nodes
  PRIVATE ${OSD_CPU} PkgConfig::OCIO Eigen3::Eigen)

if(MG_BUILD_GUI)
  add_library(mesograph_viewport STATIC
    material.cpp btf_material.cpp renderer.cpp offscreen.cpp viewport_widget.cpp)
  target_include_directories(mesograph_viewport PUBLIC ${MG_SOURCE_DIR})
  target_link_libraries(mesograph_viewport
    PUBLIC mesograph_viewport_core Qt6::Gui Qt6::OpenGL Qt6::OpenGLWidgets)
endif()
