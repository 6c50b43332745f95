# Every test_*.cpp here is one QtTest suite (its own executable, registered with CTest).
# The suites run the real mesograph-cli binary (MG_BIN_DIR "/mesograph-cli") through QProcess,
# so each depends on it.
file(GLOB suites CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${suites})
  get_filename_component(name ${src} NAME_WE)
  mg_add_test(${name} SOURCES ${src} cli_test_util.h LIBS mesograph_nodes)
  add_dependencies(${name} mesograph-cli)
  target_compile_definitions(${name} PRIVATE MG_TEST_VERSION="${PROJECT_VERSION}")
endforeach()
