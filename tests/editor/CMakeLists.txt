# Editor suites run in a real window under xvfb-run (see mg_add_test GUI).
mg_add_test(test_editor_model SOURCES test_editor_model.cpp LIBS mesograph_editor_lib GUI)
mg_add_test(test_editor_canvas SOURCES test_editor_canvas.cpp LIBS mesograph_editor_lib GUI)
mg_add_test(test_editor_panels SOURCES test_editor_panels.cpp LIBS mesograph_editor_lib GUI)
mg_add_test(test_editor_evaluation SOURCES test_editor_evaluation.cpp LIBS mesograph_editor_lib GUI)
mg_add_test(test_editor_layout SOURCES test_editor_layout.cpp LIBS mesograph_editor_lib GUI)
mg_add_test(test_editor_viewport3d SOURCES test_editor_viewport3d.cpp LIBS mesograph_editor_lib GUI)
mg_add_test(test_editor_files SOURCES test_editor_files.cpp LIBS mesograph_editor_lib GUI)
# The files suite starts the real executable (--screenshot).
add_dependencies(test_editor_files mesograph)
mg_add_test(test_editor_export SOURCES test_editor_export.cpp LIBS mesograph_editor_lib GUI)
