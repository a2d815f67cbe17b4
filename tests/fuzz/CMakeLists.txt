# libFuzzer targets (configure with CXX=clang++ -DDST_FUZZ=ON; see run_fuzzers.sh).
foreach(T fuzz_run_text fuzz_check_file)
  add_executable(${T} ${T}.cpp)
  target_link_libraries(${T} PRIVATE dst_sweep)
  target_include_directories(${T} PRIVATE ${CMAKE_SOURCE_DIR}/sweep/src)  # run_tree.hpp
  target_compile_options(${T} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${T} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
