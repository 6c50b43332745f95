# BTF database: joint compression of many materials, reconstruction, and the database nodes.
file(GLOB family_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(mesograph_nodes PRIVATE ${family_sources})
find_package(Eigen3 REQUIRED NO_MODULE GLOBAL)
target_link_libraries(mesograph_nodes PUBLIC Eigen3::Eigen)
