# The node library: one folder per family, each with pure algorithms and thin node bindings.
add_library(mesograph_nodes STATIC register_all.cpp)
target_include_directories(mesograph_nodes PUBLIC ${MG_SOURCE_DIR})
target_link_libraries(mesograph_nodes PUBLIC mesograph_graph)

add_subdirectory(io)
add_subdirectory(edit)
add_subdirectory(procedural)
add_subdirectory(btf)
add_subdirectory(features)
add_subdirectory(synthesis)
add_subdirectory(render)
add_subdirectory(morph)
add_subdirectory(database)
