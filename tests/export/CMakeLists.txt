# Every test_*.cpp here is one QtTest suite (its own executable, registered with CTest).
# JPEG: the Bonn round trip reads image sets through nodes/btf/import_image_set.cpp (libjpeg).
find_package(JPEG REQUIRED)
file(GLOB suites CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${suites})
  get_filename_component(name ${src} NAME_WE)
  mg_add_test(${name} SOURCES ${src} LIBS mesograph_nodes JPEG::JPEG)
endforeach()
# The CLI tests run mesograph-cli: build it first.
if(TARGET mesograph-cli)
  add_dependencies(test_export mesograph-cli)
endif()
