# The fuzz targets: each harness is one reader of hostile input.
#  - Always: fuzz_replay_NAME, the harness with a main that replays its seed
#    corpus (fuzz/corpus/NAME) and its regressions (fuzz/regressions/NAME:
#    inputs that once failed) — ctest's Fuzz.Replay.NAME.
#  - With BOXWOOD_FUZZ=ON (clang; tools/fuzz.sh builds it in build-fuzz with
#    ASan and UBSan): fuzz_NAME, the harness linked with libFuzzer.
set(fuzz_targets scene bpt obj gltf record http)
set(fuzz_libs_scene boxwood_scenes)
set(fuzz_libs_bpt boxwood_scenes)
set(fuzz_libs_obj boxwood_scenes)
set(fuzz_libs_gltf boxwood_scenes)
set(fuzz_libs_record boxwood_store)
set(fuzz_libs_http boxwood_service)
set(fuzz_label_http service)

foreach(name IN LISTS fuzz_targets)
  add_executable(fuzz_replay_${name} replay_main.cpp fuzz_${name}.cpp)
  boxwood_target(fuzz_replay_${name})
  target_link_libraries(fuzz_replay_${name} PRIVATE ${fuzz_libs_${name}})
  add_test(NAME Fuzz.Replay.${name}
    COMMAND fuzz_replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
      ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  if(DEFINED fuzz_label_${name})
    set_tests_properties(Fuzz.Replay.${name} PROPERTIES LABELS ${fuzz_label_${name}})
  else()
    set_tests_properties(Fuzz.Replay.${name} PROPERTIES LABELS unit)
  endif()

  if(BOXWOOD_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    boxwood_target(fuzz_${name})
    target_link_libraries(fuzz_${name} PRIVATE ${fuzz_libs_${name}})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
