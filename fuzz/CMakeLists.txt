# libFuzzer harnesses (BOXWOOD_FUZZ=ON, clang only; tools/fuzz.sh builds them in
# build-fuzz with ASan and UBSan and runs each on its seed corpus in
# fuzz/corpus/NAME). Each target is one of the readers of hostile input.
foreach(name scene bpt obj gltf record http)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  boxwood_target(fuzz_${name})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_scene PRIVATE boxwood_scenes)
target_link_libraries(fuzz_bpt PRIVATE boxwood_scenes)
target_link_libraries(fuzz_obj PRIVATE boxwood_scenes)
target_link_libraries(fuzz_gltf PRIVATE boxwood_scenes)
target_link_libraries(fuzz_record PRIVATE boxwood_store)
target_link_libraries(fuzz_http PRIVATE boxwood_service)
