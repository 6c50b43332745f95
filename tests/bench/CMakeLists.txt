# mesograph-bench: every benchmark of the project in one Google Benchmark binary.
# Each module adds its own bench_<module>.cpp here; names follow the issues (blur_1024, ...).
find_package(benchmark REQUIRED)
file(GLOB MG_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(mesograph-bench ${MG_BENCH_SOURCES})
target_link_libraries(mesograph-bench PRIVATE mesograph_nodes benchmark::benchmark)
target_compile_definitions(mesograph-bench PRIVATE MG_PRESETS_DIR="${PROJECT_SOURCE_DIR}/presets")
