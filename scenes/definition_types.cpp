#include "scenes/definition_types.h"

namespace boxwood {

// Each type's reader lives beside what it builds.
Part read_group(SceneReader&, const Json&, const std::string&);    // shape_definitions.cpp
Part read_box(SceneReader&, const Json&, const std::string&);      // shape_definitions.cpp
Part read_rect(SceneReader&, const Json&, const std::string&);     // shape_definitions.cpp
Part read_polygon(SceneReader&, const Json&, const std::string&);  // shape_definitions.cpp
Part read_city(SceneReader&, const Json&, const std::string&);     // city.cpp
Part read_bezier(SceneReader&, const Json&, const std::string&);   // bezier_definition.cpp
Part read_tree(SceneReader&, const Json&, const std::string&);     // tree_definition.cpp
Part read_mesh(SceneReader&, const Json&, const std::string&);     // mesh_definition.cpp
Part read_vdb(SceneReader&, const Json&, const std::string&);      // vdb_definition.cpp

namespace {

constexpr DefinitionType kTypes[] = {
    {"group", read_group},     {"box", read_box},   {"rect", read_rect},
    {"polygon", read_polygon}, {"city", read_city}, {"bezier", read_bezier},
    {"tree", read_tree},       {"mesh", read_mesh}, {"vdb", read_vdb},
};

}  // namespace

const DefinitionType* find_definition_type(const std::string& name) {
  for (const DefinitionType& t : kTypes)
    if (name == t.name) return &t;
  return nullptr;
}

std::string definition_type_names() {
  std::string out;
  for (const DefinitionType& t : kTypes) out.append(out.empty() ? "" : ", ").append(t.name);
  return out;
}

}  // namespace boxwood
