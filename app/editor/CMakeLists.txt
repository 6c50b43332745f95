# The editor (issue 8): a static library with everything (so the GUI tests link the same code)
# and a tiny executable.
set(CMAKE_AUTOMOC ON)
add_library(mesograph_editor_lib STATIC
  background_evaluator.cpp canvas_style.cpp connection_item.cpp data_preview.cpp
  editor_app.cpp exposed_panel.cpp graph_commands.cpp graph_model.cpp graph_scene.cpp
  graph_view.cpp image_view.cpp inspector.cpp main_window.cpp node_item.cpp node_menu.cpp
  preset_browser.cpp)
target_include_directories(mesograph_editor_lib PUBLIC ${MG_SOURCE_DIR} ${MG_SOURCE_DIR}/app/editor)
target_link_libraries(mesograph_editor_lib PUBLIC mesograph_nodes Qt6::Widgets)

add_executable(mesograph main.cpp)
target_link_libraries(mesograph PRIVATE mesograph_editor_lib)
