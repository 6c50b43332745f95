target_sources(mesograph_nodes PRIVATE register.cpp)
