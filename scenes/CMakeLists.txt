# The scene format and what it builds: the reader and its table of definition
# types (each type's reader beside its generator), the built-in scenes, the
# city and the .bpt patches, mesh import and OpenVDB import.

# builtin:teapot needs no file: the patch data is compiled in.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/teapot.bpt TEAPOT_BPT)
configure_file(teapot_data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/teapot_data.cpp @ONLY)

add_library(boxwood_scenes
  scene_json.cpp scene_reader.cpp definition_types.cpp shape_definitions.cpp builtin.cpp
  city.cpp bpt.cpp bezier_definition.cpp tree_definition.cpp vdb_definition.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/teapot_data.cpp)
boxwood_target(boxwood_scenes)
target_link_libraries(boxwood_scenes PUBLIC boxwood_core nlohmann_json::nlohmann_json)

# Mesh import: OBJ through tinyobjloader (its double-precision build), glTF
# through tinygltf, whose header needs stb_image from libstb-dev.
find_package(tinyobjloader CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
target_sources(boxwood_scenes PRIVATE mesh.cpp mesh_obj.cpp mesh_gltf.cpp
  mesh_faces.cpp mesh_build.cpp mesh_definition.cpp principal_axes.cpp
  auto_hierarchy.cpp auto_share.cpp icosphere.cpp patch_set.cpp)
target_link_libraries(boxwood_scenes PRIVATE tinyobjloader::tinyobjloader_double TinyGLTF::TinyGLTF
  PkgConfig::STB)

# OpenVDB grids: files are read by vdb_file.cpp with blosc and zlib; only the
# built-in grids need OpenVDB, made by a module loaded on first use
# (scenes/vdb_module.h), so a process that renders a file never maps OpenVDB.
pkg_check_modules(BLOSC REQUIRED IMPORTED_TARGET blosc)
find_package(ZLIB REQUIRED)
target_sources(boxwood_scenes PRIVATE vdb_file.cpp vdb_mirror.cpp vdb_module.cpp)
target_link_libraries(boxwood_scenes PRIVATE PkgConfig::BLOSC ZLIB::ZLIB)
add_library(boxwood_openvdb MODULE vdb_import.cpp)
boxwood_target(boxwood_openvdb)
target_link_libraries(boxwood_openvdb PRIVATE OpenVDB::openvdb)
add_dependencies(boxwood_scenes boxwood_openvdb)
target_compile_definitions(boxwood_scenes PRIVATE
  BOXWOOD_VDB_MODULE_NAME="$<TARGET_FILE_NAME:boxwood_openvdb>"
  BOXWOOD_VDB_MODULE_PATH="$<TARGET_FILE:boxwood_openvdb>")
