# libFuzzer targets (clang only): configure with -DCMAKE_CXX_COMPILER=clang++ -DGRASPLAB_FUZZ=ON.
foreach(target fuzz_descriptor fuzz_urdf)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE grasplab)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
