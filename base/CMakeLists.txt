# The few pieces every room uses: hashes, fingerprints, paths and list splitting, files that
# appear atomically, bounded reads of files, optional modules loaded on first use,
# prefaulting, a huge-page heap. Knows nothing of the renderer.
add_library(boxwood_base paths.cpp atomic_file.cpp fingerprint.cpp module.cpp prefault.cpp huge_heap.cpp
                         read_file.cpp)
boxwood_target(boxwood_base)
target_link_libraries(boxwood_base PRIVATE ${CMAKE_DL_LIBS})
