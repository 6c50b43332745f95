# QtTest suites, one executable per suite, all driven by CTest.
# mg_add_test(NAME SOURCES... [LIBS libs...] [GUI]) — GUI suites run under xvfb-run with a real
# X server (OpenGL through Mesa); the others run with the offscreen platform.
function(mg_add_test name)
  cmake_parse_arguments(T "GUI" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE Qt6::Test ${T_LIBS})
  target_compile_definitions(${name} PRIVATE MG_TEST_DATA_DIR="${MG_SOURCE_DIR}/tests/data"
                                             MG_SOURCE_DIR="${MG_SOURCE_DIR}"
                                             MG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  if(T_GUI)
    add_test(NAME ${name}
             COMMAND xvfb-run -a -s "-screen 0 1920x1080x24" $<TARGET_FILE:${name}>)
  else()
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(graph)
add_subdirectory(io)
add_subdirectory(edit)
add_subdirectory(procedural)
add_subdirectory(btf)
add_subdirectory(synthesis)
add_subdirectory(render)
add_subdirectory(cli)
add_subdirectory(morph)
add_subdirectory(database)
add_subdirectory(export)
if(MG_BUILD_GUI)
  add_subdirectory(editor)
  add_subdirectory(viewport)
endif()
if(MG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
