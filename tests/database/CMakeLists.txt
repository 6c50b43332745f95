# Every test_*.cpp here is one QtTest suite (its own executable, registered with CTest).
# test_database_graph also runs the real mesograph-cli (`db strip`), so it depends on it.
file(GLOB suites CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${suites})
  get_filename_component(name ${src} NAME_WE)
  mg_add_test(${name} SOURCES ${src} LIBS mesograph_nodes)
endforeach()
add_dependencies(test_database_graph mesograph-cli)
