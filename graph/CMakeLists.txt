# The engine and the value types. QtCore only (JSON), no GUI, no node knowledge.
add_library(mesograph_graph STATIC
  allocator.cpp atomic_file.cpp cache.cpp mapped_file.cpp coord_map.cpp data.cpp evaluator.cpp graph.cpp graph_file.cpp
  image.cpp node_def.cpp parallel.cpp param.cpp registry.cpp site_set.cpp)
target_include_directories(mesograph_graph PUBLIC ${MG_SOURCE_DIR})
target_link_libraries(mesograph_graph PUBLIC Qt6::Core glm::glm Threads::Threads)
