# The few pieces every room uses: hashes, fingerprints, paths and list splitting, files that
# appear atomically. Knows nothing of the renderer.
add_library(boxwood_base paths.cpp atomic_file.cpp fingerprint.cpp)
boxwood_target(boxwood_base)
