# mesograph-cli: headless evaluation and inspection. Links the node library only (QtCore through
# the engine); no Qt Gui/Widgets/OpenGL, so it runs with no display. Every .cpp here is part of
# it: a new command is a cmd_<name>.cpp plus its line in main.cpp's command table.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(mesograph-cli ${cli_sources})
# `render` uses the viewport's GL-free core (CPU renderer, OpenSubdiv meshes, OCIO on the CPU).
target_link_libraries(mesograph-cli PRIVATE mesograph_nodes mesograph_viewport_core)
target_compile_definitions(mesograph-cli PRIVATE MG_VERSION="${PROJECT_VERSION}")
