add_library(boxwood_core
  access_trace.cpp affine.cpp box.cpp builder.cpp camera.cpp child_blocks.cpp effect_plan.cpp
  face_array.cpp graph_stats.cpp image.cpp node.cpp reference.cpp render.cpp shade.cpp terminal.cpp
  trace.cpp
  bezier.cpp expander.cpp gather.cpp patch_expander.cpp patch_piece.cpp patch_search.cpp kept_expansions.cpp
  parallel_for.cpp polygon.cpp tree_expander.cpp vdb_surface.cpp
  vdb_fog.cpp)
boxwood_target(boxwood_core)
target_link_libraries(boxwood_core PUBLIC boxwood_base TBB::tbb Threads::Threads)
# The library's own calls (the patch search's steps, the tracer's) bound
# directly, and inlined within a file, not made through the PLT: nothing
# interposes its symbols. Its square roots are instructions, with no call kept
# for errno (which nothing reads): the same bits.
target_compile_options(boxwood_core PRIVATE -fno-semantic-interposition -fno-math-errno)
target_link_options(boxwood_core PRIVATE -Wl,-Bsymbolic-functions)
