# Measured-BTF import (import_image_set.cpp decodes JPEG with libjpeg). Included from
# nodes/btf/CMakeLists.txt; also works as CMAKE_PROJECT_INCLUDE (before mesograph_nodes exists),
# in which case the link is deferred to the end of the top-level directory.
find_package(JPEG REQUIRED GLOBAL)
function(mg_link_btf_import)
  target_link_libraries(mesograph_nodes PUBLIC JPEG::JPEG)
endfunction()
if(TARGET mesograph_nodes)
  mg_link_btf_import()
else()
  cmake_language(DEFER CALL mg_link_btf_import)
endif()
