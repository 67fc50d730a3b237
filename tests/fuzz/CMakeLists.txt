# libFuzzer needs clang (Debian: clang, libclang-rt-14-dev).
add_executable(fuzz_core fuzz_core.cpp)
target_link_libraries(fuzz_core PRIVATE gtmr)
target_link_options(fuzz_core PRIVATE -fsanitize=fuzzer)
