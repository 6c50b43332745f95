cmake_minimum_required(VERSION 3.25)
project(MesoGraph VERSION 0.1.0 LANGUAGES C CXX)

# Procedural editing of measured BTFs (Müller, Sarlette & Klein, EGSR 2007) as a node graph.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_AUTOMOC ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MG_BUILD_TESTS "Build the test suites" ON)
option(MG_BUILD_BENCH "Build the benchmarks (Google Benchmark)" ON)
option(MG_BUILD_GUI "Build the editor and the viewport (Qt Widgets, OpenGL)" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

add_compile_options(-Wall -Wextra)
# GCC 12 reports false -Wrestrict positives inside libstdc++ string concatenation at -O3
# (GCC bug 105329); they point at no code of ours.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  # Hot loops are written for auto-vectorisation; x86-64-v2 (SSE4.2) runs on any CI machine.
  add_compile_options(-O3)
endif()
if(MG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(Qt6 REQUIRED COMPONENTS Core)
find_package(glm REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3F REQUIRED IMPORTED_TARGET fftw3f)
if(MG_BUILD_GUI)
  find_package(Qt6 REQUIRED COMPONENTS Gui Widgets OpenGL OpenGLWidgets Concurrent)
endif()
if(MG_BUILD_TESTS)
  find_package(Qt6 REQUIRED COMPONENTS Test)
  enable_testing()
endif()

set(MG_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(graph)
add_subdirectory(nodes)
# Always: the CLI links the viewport's GL-free core (its GL part needs MG_BUILD_GUI).
add_subdirectory(viewport)
add_subdirectory(app)
if(MG_BUILD_TESTS)
  add_subdirectory(tests)
endif()
