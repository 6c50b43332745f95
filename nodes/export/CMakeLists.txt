# All .cpp files of the family (algorithms and node bindings) go into mesograph_nodes.
file(GLOB family_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(mesograph_nodes PRIVATE ${family_sources})
