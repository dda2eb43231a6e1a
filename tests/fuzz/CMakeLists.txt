# libFuzzer targets (configure with clang and -DSEGREFINE_FUZZ=ON; scripts/test.sh runs each for a bounded time).
# The core library is built with -fsanitize=fuzzer-no-link,address,undefined (top-level CMakeLists.txt).
foreach(target fuzz_mesh_readers fuzz_refine)
  add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/${target}.cpp)
  target_link_libraries(${target} PRIVATE segrefine_core)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_include_directories(fuzz_refine PRIVATE ${PROJECT_SOURCE_DIR}/tests/native)
