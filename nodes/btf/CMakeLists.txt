# All .cpp files of the family (algorithms and node bindings) go into mesograph_nodes.
file(GLOB family_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(mesograph_nodes PRIVATE ${family_sources})
# BTF payloads are stored as half floats (Imath::half, from OpenEXR's Imath).
target_link_libraries(mesograph_nodes PUBLIC Imath::Imath)
# btf.reconstruct integrates normals with FFTW (single precision, Frankot–Chellappa).
target_link_libraries(mesograph_nodes PUBLIC PkgConfig::FFTW3F)
# Measured-BTF importers (Bonn UBO2003/ATRIUM/UTIA image sets, UBO2014 DFMF).
include(${CMAKE_CURRENT_SOURCE_DIR}/import.cmake)
