# Three test binaries, one per folder, each a tier with its ctest label:
#   unit/     the kernel in-process (core, scenes, store, frontend, bench
#             reports): no HTTP, no OpenImageIO; `ctest -L unit`
#   service/  the tile service's and image files' pieces in-process; `-L service`
#   process/  tests that start the boxwood binary (or a peer such as
#             vdb_render); `-L process`
# On top, `concurrent` marks the tests of the concurrent parts (threads, the
# working set, the store, the service: what the ThreadSanitizer run selects)
# and `slow` those of more than about two seconds. Tests that run the CLI find
# it through BOXWOOD_BIN, and scene files through BOXWOOD_SOURCE_DIR.
include(GoogleTest)

function(boxwood_test_binary name folder label)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/test_*.cpp)
  add_executable(${name} ${sources})
  boxwood_target(${name})
  target_link_libraries(${name} PRIVATE GTest::gtest_main GTest::gmock ${ARGN})
  target_compile_definitions(${name} PRIVATE
    BOXWOOD_BIN="$<TARGET_FILE:boxwood>"
    BOXWOOD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${label})
endfunction()

boxwood_test_binary(boxwood_unit_tests unit unit boxwood_frontend boxwood_bench_report)
boxwood_test_binary(boxwood_service_tests service service boxwood_service boxwood_imageio)
boxwood_test_binary(boxwood_process_tests process process boxwood_service boxwood_imageio
  boxwood_store)
add_dependencies(boxwood_process_tests boxwood)
# test_vdb_openvdb.cpp compares with OpenVDB's own intersector and vdb_render.
target_link_libraries(boxwood_process_tests PRIVATE OpenVDB::openvdb)

# The extra labels, by test name, applied when ctest reads the discovered tests.
set(CONCURRENT "(^|/)(AccessTraceStore|Determinism|WorkingSet|WorkingSetConcurrent|Lru[A-Za-z]*|StoreRender|StoreRoundTrip|Store[A-Za-z]*|Patches|Mesh[A-Za-z]*|FaceArray|Vdb[A-Za-z]*|TileCache|RenderGate|TileMath|Etag|Serve[A-Za-z]*)[./]")
set(SLOW "(ServeIdentity[.]Tiles|ServeMemory[.]|ServeCrash[.]|ServeSlowClients[.]Dripping|Hostile[.]|ServeReplicas[A-Za-z]*[.]|SlurmShards[.]|RenderShards[.](AnImage|AKilled|Shards)|ServeViewer[.]|StoreCli[.]AKilledBuild|ServeHttp[.]RawProtocolAbuse|StoreRoundTrip[.]|VdbFuzz[.]|VdbFog[.]MediumAbsorbs|MeshObj[.]LargeFile)")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/labels.cmake "
foreach(tier unit service process)
  foreach(t IN LISTS boxwood_\${tier}_tests_TESTS)
    set(labels \${tier})
    if(t MATCHES \"${CONCURRENT}\")
      list(APPEND labels concurrent)
    endif()
    if(t MATCHES \"${SLOW}\")
      list(APPEND labels slow)
    endif()
    set_tests_properties(\"\${t}\" PROPERTIES LABELS \"\${labels}\")
    # One local Slurm cluster at a time: two on one host share its cores and
    # its name, and a slow pair must not look like a hang.
    if(t MATCHES \"^SlurmShards[.]\")
      set_tests_properties(\"\${t}\" PROPERTIES RESOURCE_LOCK local_slurm_cluster)
    endif()
  endforeach()
endforeach()
")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/labels.cmake)

# The dependency rule between the rooms (docs/ARCHITECTURE.md).
add_test(NAME Layout.IncludesFollowTheRule COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check_layout.sh)
set_tests_properties(Layout.IncludesFollowTheRule PROPERTIES LABELS unit)
