# libFuzzer targets (clang only): each parser gets arbitrary bytes; ASan + UBSan come from
# SEGUE_SANITIZE. Run: build/fuzz/fuzz/fuzz_bvh -max_total_time=60 CORPUS_DIR
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SEGUE_FUZZ needs clang (use the 'fuzz' preset)")
endif()
foreach(t fuzz_bvh fuzz_asf_amc fuzz_definition)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE segue_io segue_retarget)
  target_compile_options(${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
  segue_target_options(${t})
endforeach()
