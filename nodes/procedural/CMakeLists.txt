# All .cpp files of the family (algorithms and node bindings) go into mesograph_nodes.
file(GLOB family_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(mesograph_nodes PRIVATE ${family_sources})
# The sample elimination's pair weights and the crack profiles take square roots of numbers
# that are never negative: without errno bookkeeping those loops vectorise (sqrt is correctly
# rounded either way: same bits).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/sample_elimination.cpp
                                ${CMAKE_CURRENT_SOURCE_DIR}/crack_voronoi.cpp
                                TARGET_DIRECTORY mesograph_nodes
                                PROPERTIES COMPILE_OPTIONS -fno-math-errno)
endif()
