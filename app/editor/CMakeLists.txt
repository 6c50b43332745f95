# The editor (issue 8): a static library with everything (so the GUI tests link the same code)
# and a tiny executable.
set(CMAKE_AUTOMOC ON)
add_library(mesograph_editor_lib STATIC
  background_evaluator.cpp canvas_style.cpp connection_item.cpp data_preview.cpp editor_app.cpp
  editor_layer.cpp exposed_panel.cpp graph_commands.cpp graph_model.cpp graph_scene.cpp
  export_dialog.cpp graph_view.cpp image_view.cpp inspector.cpp layer_items.cpp main_window.cpp map_input_row.cpp node_item.cpp
  node_menu.cpp preset_browser.cpp viewport_panel.cpp)
target_include_directories(mesograph_editor_lib PUBLIC ${MG_SOURCE_DIR} ${MG_SOURCE_DIR}/app/editor)
# The 3D dock hosts viewport/'s ViewportWidget.
target_link_libraries(mesograph_editor_lib PUBLIC mesograph_nodes mesograph_viewport Qt6::Widgets)

add_executable(mesograph main.cpp)
target_link_libraries(mesograph PRIVATE mesograph_editor_lib)
