// Reading a scene document (scenes/README.md) into a Scene. The reader owns
// what every definition type needs: checked access to JSON values (messages
// name the place, "file: definitions.x.size: ..."), the scene's materials,
// references to other definitions and their transforms, and the builder.
// Each definition type's own reader is a function registered in one table
// (scenes/definition_types.cpp) that is given this reader.
#pragma once
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "core/builder.h"
#include "core/scene.h"

namespace boxwood {

// Keeps the file's order (views: the first is the default).
using Json = nlohmann::ordered_json;

class SceneReader {
 public:
  SceneReader(const Json& doc, std::string origin, std::string base_dir, GraphSink* sink);
  Scene read();

  // Checked access: each fails with a message naming `where`.
  [[noreturn]] void fail(const std::string& where, const std::string& what) const;
  void only_keys(const Json& j, const std::string& where, std::initializer_list<const char*> keys);
  double number(const Json& j, const std::string& where) const;
  double number_or(const Json& j, const char* key, double fallback, const std::string& where);
  // An integer from lo to hi (`fallback` when the key is absent).
  int integer_or(const Json& j, const char* key, int fallback, int lo, int hi,
                 const std::string& where);
  bool boolean_or(const Json& j, const char* key, bool fallback, const std::string& where);
  Vec3 vec3(const Json& j, const std::string& where) const;
  const Json& object(const Json& j, const std::string& where) const;
  const Json& array(const Json& j, const std::string& where) const;
  std::string string(const Json& j, const std::string& where) const;
  // The value of a key the definition must have.
  const Json& required(const Json& def, const char* key, const std::string& where,
                       const std::string& why) const;

  // Materials: by name, a definition's "material" (default: the scene's
  // "default"), and a generator's named material, added when the scene does
  // not define it.
  uint32_t material(const std::string& name, const std::string& where);
  uint32_t material_of(const Json& def, const std::string& where);
  uint32_t generated_material(const std::string& name, const Material& m);
  const Material& material_at(uint32_t index) const { return materials_.at(index); }

  // A reference (or an inline definition) and its "transform".
  Part reference(const Json& ref, const std::string& where);
  Affine transform(const Json& ref, const std::string& where);

  GraphBuilder& builder() { return *builder_; }
  MemoryGraph& graph() { return *graph_; }
  // Where a relative file name of the scene is found.
  std::string file_path(const std::string& name) const;
  // Nodes that automatic sharing did not store again (`info`'s "merged").
  void count_merged(uint64_t n) { merged_ += n; }

 private:
  Part definition(const std::string& name);
  Part build(const Json& def, const std::string& where);
  void read_materials();
  void read_lights(Scene& s);
  void read_views(Scene& s);
  void read_effects(Scene& s);

  const Json& doc_;
  std::string origin_, base_dir_;
  GraphSink* sink_;
  MemoryGraph* graph_ = nullptr;
  std::unique_ptr<GraphBuilder> builder_;
  std::vector<Material> materials_;
  std::map<std::string, uint32_t> material_index_;
  std::map<std::string, Part> built_;
  std::set<std::string> building_;  // definitions being built: a repeat is a cycle
  uint64_t merged_ = 0;
};

}  // namespace boxwood
