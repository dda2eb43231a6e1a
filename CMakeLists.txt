cmake_minimum_required(VERSION 3.18)
project(segrefine VERSION 0.1.0 LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "In-source builds are refused: use cmake -S . -B build")
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SEGREFINE_TESTS "Build and register the tests" ON)
# Blender runs Debian's /usr/bin/python3: the module must be built for that interpreter.
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the module is built for (Blender's)")
set(SEGREFINE_BLENDER blender CACHE STRING "Blender executable for the Blender test tier")

# Sanitizer tier (scripts/test.sh, build-asan): ASan + UBSan on everything built here; undefined behaviour aborts
# the test instead of printing and going on. Build only segrefine_tests and segrefine with it (the Python module
# would need libasan preloaded into python).
option(SEGREFINE_SANITIZE "Build with -fsanitize=address,undefined (the sanitizer test tier)" OFF)
if(SEGREFINE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# Fuzz tier (scripts/test.sh, build-fuzz, clang with libFuzzer): the library is instrumented for coverage, ASan and
# UBSan; tests/fuzz holds the fuzz targets.
option(SEGREFINE_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)
if(SEGREFINE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/portable.cmake)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # the refine report's JSON (report_json.cpp)

# Core library. CGAL is confined to the files in SEGREFINE_CGAL_SOURCES (slow to compile).
file(GLOB SEGREFINE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/native/src/*.cpp)
add_library(segrefine_core STATIC ${SEGREFINE_SOURCES})
target_include_directories(segrefine_core PUBLIC ${PROJECT_SOURCE_DIR}/native/include)
target_link_libraries(segrefine_core PUBLIC Eigen3::Eigen PRIVATE CGAL::CGAL nlohmann_json::nlohmann_json)
target_compile_options(segrefine_core PRIVATE -Wall -Wextra)

# Python module, staged with the add-on sources as an importable package: build/addon/segrefine.
file(GLOB SEGREFINE_BINDINGS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/native/python/*.cpp)
pybind11_add_module(_segrefine ${SEGREFINE_BINDINGS})
target_link_libraries(_segrefine PRIVATE segrefine_core)
segrefine_make_portable(_segrefine)
target_compile_definitions(_segrefine PRIVATE SEGREFINE_VERSION="${PROJECT_VERSION}")
# The add-on's options.py writes the staged module's options schema beside it (options_schema.json, read when the
# module does not load). A sanitized module needs the sanitizer runtimes preloaded into Python.
set(SEGREFINE_ADDON_STAGE ${PROJECT_BINARY_DIR}/addon/segrefine)
set(SEGREFINE_SCHEMA_ENV PYTHONPATH=${PROJECT_BINARY_DIR}/addon)
if(SEGREFINE_SANITIZE)
  foreach(runtime asan ubsan)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=lib${runtime}.so
                    OUTPUT_VARIABLE SEGREFINE_${runtime} OUTPUT_STRIP_TRAILING_WHITESPACE)
  endforeach()
  list(APPEND SEGREFINE_SCHEMA_ENV LD_PRELOAD=${SEGREFINE_asan}:${SEGREFINE_ubsan} ASAN_OPTIONS=detect_leaks=0)
endif()
# Staged anew each build, so a module removed from addon/ is not packaged from an old copy.
add_custom_target(addon_stage ALL
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${SEGREFINE_ADDON_STAGE}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SEGREFINE_ADDON_STAGE}
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/addon ${SEGREFINE_ADDON_STAGE}
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:_segrefine> ${SEGREFINE_ADDON_STAGE}/
  COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/blender_manifest.toml ${SEGREFINE_ADDON_STAGE}/
  COMMAND ${CMAKE_COMMAND} -E env ${SEGREFINE_SCHEMA_ENV} ${Python_EXECUTABLE} -B -m segrefine.options
  DEPENDS _segrefine
  VERBATIM
  COMMENT "Staging the add-on package in ${SEGREFINE_ADDON_STAGE}")
# The Python package (segrefine.batch) with the module beside it: PYTHONPATH=build/python. Not build/segrefine,
# which is the command line, nor build/addon, whose package of the same name is the Blender add-on.
set(SEGREFINE_PYTHON_STAGE ${PROJECT_BINARY_DIR}/python)
add_custom_target(python_stage ALL
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${SEGREFINE_PYTHON_STAGE}/segrefine
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SEGREFINE_PYTHON_STAGE}/segrefine
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/python/segrefine ${SEGREFINE_PYTHON_STAGE}/segrefine
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:_segrefine> ${SEGREFINE_PYTHON_STAGE}/
  DEPENDS _segrefine
  COMMENT "Staging the segrefine Python package in ${SEGREFINE_PYTHON_STAGE}")

# Command-line tools.
file(GLOB SEGREFINE_TOOLS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/native/tools/*.cpp)
if(SEGREFINE_TOOLS)
  add_executable(segrefine ${SEGREFINE_TOOLS})
  find_package(CLI11 2 CONFIG REQUIRED)  # the command-line parser (cli_common.cpp)
  target_link_libraries(segrefine PRIVATE segrefine_core nlohmann_json::nlohmann_json CLI11::CLI11)
  install(TARGETS segrefine RUNTIME DESTINATION bin)
endif()

if(SEGREFINE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SEGREFINE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Micro-benchmarks (bench/native), built only on request (`ninja segrefine_bench`) and kept out of ctest.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(segrefine_bench EXCLUDE_FROM_ALL ${PROJECT_SOURCE_DIR}/bench/native/fmm_speed.cpp)
  target_link_libraries(segrefine_bench PRIVATE segrefine_core benchmark::benchmark)
  target_include_directories(segrefine_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/native)
  target_compile_definitions(segrefine_bench PRIVATE SEGREFINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
