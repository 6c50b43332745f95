add_subdirectory(cli)
if(MG_BUILD_GUI)
  add_subdirectory(editor)
endif()
