// The scene format's definition types, by their "type": one table, each row
// a name and the function that reads that type's definition and builds it.
// Adding a type is one file (its reader, beside its generator) and one row.
#pragma once
#include <string>

#include "scenes/scene_reader.h"

namespace boxwood {

// Reads definition `def` (its keys checked), found at `where`, and builds it.
// Fails through the reader; may throw std::invalid_argument("where: why").
using ReadDefinition = Part (*)(SceneReader& reader, const Json& def, const std::string& where);

struct DefinitionType {
  const char* name;
  ReadDefinition read;
};

// The type named `name`, or null.
const DefinitionType* find_definition_type(const std::string& name);
// "group, box, ..." for messages.
std::string definition_type_names();

}  // namespace boxwood
