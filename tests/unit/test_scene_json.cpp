// Bad scene files are refused with one clear line that says where and what:
// NaN or infinite numbers, malformed JSON (with line:column), unknown
// definition types, references and materials, cycles, invalid shapes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/trace.h"
#include "scenes/scene_json.h"

namespace boxwood {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

std::string error_of(const std::string& text) {
  try {
    load_scene_text(text, "scene.json", ".");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(accepted)";
}

const auto kOneLine = Not(HasSubstr("\n"));

TEST(SceneJson, AValidSceneLoads) {
  Scene s = load_scene_text(R"({
    "materials": {"red": {"diffuse": [0.8, 0.1, 0.1]}},
    "definitions": {"b": {"type": "box", "size": [1, 2, 3], "material": "red"}},
    "root": [{"ref": "b", "transform": [{"scale": 2}, {"translate": [0, 0, 3]}]}],
    "lights": [{"position": [5, 5, 5]}],
    "views": {"front": {"eye": [0, -10, 3], "look": [0, 0, 3]}}
  })",
                            "scene.json", ".");
  EXPECT_EQ(s.counts.terminal_instanced, 6u);
  EXPECT_EQ(s.views.size(), 1u);
  EXPECT_EQ(s.materials.size(), 2u);
}

TEST(SceneJson, InlineDefinitionIsPlacedByItsTransform) {
  Scene s = load_scene_text(R"({"root": [
      {"type": "rect", "size": [1, 1], "transform": [{"translate": [0, 0, 5]}]},
      {"type": "rect", "size": [1, 1], "transform": [{"translate": [3, 0, 0]}]}]})",
                            "scene.json", ".");
  TraceCounters counters;
  Tracer tracer(s, counters);
  Hit h = tracer.nearest(RayType::Primary, {{0, 0, 10}, {0, 0, -1}}, 0, kInfinity, {});
  ASSERT_TRUE(h.found());
  EXPECT_DOUBLE_EQ(h.t, 5);
  h = tracer.nearest(RayType::Primary, {{3, 0, 10}, {0, 0, -1}}, 0, kInfinity, {});
  ASSERT_TRUE(h.found());
  EXPECT_DOUBLE_EQ(h.t, 10);
}

TEST(SceneJson, OverflowingNumberIsRefused) {
  // 1e999 overflows to infinity in a double.
  std::string e = error_of(R"({"root": [{"type": "box", "size": [1e999, 1, 1]}]})");
  EXPECT_THAT(e, AllOf(HasSubstr("scene.json:1:36:"), HasSubstr("'1e999'"), HasSubstr("infinite"),
                       kOneLine));
  e = error_of(R"({"root": [{"type": "box", "size": [1, 1, 1],
                  "transform": [{"translate": [0, -1e999, 0]}]}]})");
  EXPECT_THAT(e, AllOf(HasSubstr("scene.json:2:"), HasSubstr("'-1e999'"), HasSubstr("infinite")));
  e = error_of(R"({"root": [{"type": "rect", "size": [1, 1]}],
                  "views": {"v": {"eye": [0, 0, 1e999], "look": [0, 0, 0]}}})");
  EXPECT_THAT(e, AllOf(HasSubstr("scene.json:2:"), HasSubstr("infinite")));
}

TEST(SceneJson, NaNIsNotJson) {
  std::string e = error_of("{\"root\": [{\"type\": \"rect\", \"size\": [NaN, 1]}]}");
  EXPECT_THAT(e, AllOf(HasSubstr("scene.json:1:"), HasSubstr("malformed JSON"), kOneLine));
}

TEST(SceneJson, MalformedJsonReportsLineAndColumn) {
  // A missing comma on line 3: the unexpected token "size" spans columns 20-25.
  std::string e =
      error_of("{\n  \"root\": [\n    {\"type\": \"box\" \"size\": [1, 1, 1]}\n  ]\n}\n");
  EXPECT_THAT(e, AllOf(HasSubstr("scene.json:3:"), HasSubstr("malformed JSON"), kOneLine));
  int col = std::stoi(e.substr(e.find(":3:") + 3));
  EXPECT_GE(col, 19);
  EXPECT_LE(col, 26);
  // Truncated input.
  EXPECT_THAT(error_of("{\"root\": [\n"), AllOf(HasSubstr("malformed JSON"), kOneLine));
  EXPECT_THAT(error_of(""), HasSubstr("malformed JSON"));
}

TEST(SceneJson, UnknownDefinitionTypeIsRefused) {
  std::string e = error_of(R"({"definitions": {"s": {"type": "sphere"}}, "root": [{"ref": "s"}]})");
  EXPECT_THAT(e, AllOf(HasSubstr("definitions.s.type"), HasSubstr("'sphere'"), kOneLine));
}

TEST(SceneJson, UnknownReferenceIsRefused) {
  std::string e = error_of(R"({"root": [{"ref": "nowhere"}]})");
  EXPECT_THAT(e, AllOf(HasSubstr("root[0].ref"), HasSubstr("'nowhere'"), kOneLine));
  e = error_of(R"({"definitions": {"g": {"type": "group", "children": [{"ref": "gone"}]}},
                   "root": [{"ref": "g"}]})");
  EXPECT_THAT(e, AllOf(HasSubstr("definitions.g.children[0].ref"), HasSubstr("'gone'")));
}

TEST(SceneJson, UnknownMaterialIsRefused) {
  std::string e = error_of(R"({"root": [{"type": "box", "size": [1, 1, 1], "material": "gold"}]})");
  EXPECT_THAT(e, AllOf(HasSubstr("root[0].material"), HasSubstr("'gold'"), kOneLine));
}

TEST(SceneJson, CycleOfDefinitionsIsRefused) {
  std::string e = error_of(R"({"definitions": {
      "a": {"type": "group", "children": [{"ref": "b"}]},
      "b": {"type": "group", "children": [{"ref": "c"}]},
      "c": {"type": "group", "children": [{"ref": "a"}]}},
    "root": [{"ref": "a"}]})");
  EXPECT_THAT(e, AllOf(HasSubstr("cycle"), kOneLine));
  e = error_of(R"({"definitions": {"self": {"type": "group", "children": [{"ref": "self"}]}},
                   "root": [{"ref": "self"}]})");
  EXPECT_THAT(e, AllOf(HasSubstr("definitions.self"), HasSubstr("cycle")));
}

TEST(SceneJson, InvalidShapesAndTransformsAreRefused) {
  EXPECT_THAT(error_of(R"({"root": [{"type": "polygon",
                           "points": [[0, 0, 0], [2, 1, 0], [4, 0, 0], [2, 3, 0]]}]})"),
              AllOf(HasSubstr("root[0]"), HasSubstr("not convex"), kOneLine));
  EXPECT_THAT(error_of(R"({"root": [{"type": "polygon",
                           "points": [[0, 0, 0], [1, 0, 0], [1, 1, 1], [0, 1, 0]]}]})"),
              HasSubstr("not planar"));
  EXPECT_THAT(error_of(R"({"root": [{"type": "box", "size": [1, 0, 1]}]})"), HasSubstr("positive"));
  EXPECT_THAT(error_of(R"({"root": [{"type": "box", "size": [1, 1, 1],
                           "transform": [{"scale": [1, 0, 1]}]}]})"),
              AllOf(HasSubstr("root[0].transform[0].scale"), HasSubstr("singular")));
  EXPECT_THAT(error_of(R"({"root": [{"type": "box", "size": [1, 1, 1],
                           "transform": [{"shear": 1}]}]})"),
              HasSubstr("unknown transform 'shear'"));
}

TEST(SceneJson, StructuralMistakesAreRefused) {
  EXPECT_THAT(error_of("[]"), HasSubstr("expected an object"));
  EXPECT_THAT(error_of("{}"), HasSubstr("root"));
  EXPECT_THAT(error_of(R"({"root": []})"), HasSubstr("empty"));
  EXPECT_THAT(error_of(R"({"root": [{"type": "rect", "size": [1, 1]}], "colour": 1})"),
              HasSubstr("unknown key 'colour'"));
  EXPECT_THAT(error_of(R"({"root": [{"type": "rect", "size": [1, "x"]}]})"),
              HasSubstr("root[0].size[1]: expected a number"));
  EXPECT_THAT(error_of(R"({"root": [{"type": "rect", "size": [1, 1]}], "effects": ["fog"]})"),
              HasSubstr("unknown effect 'fog'"));
}

TEST(SceneJson, MissingFileIsRefused) {
  try {
    load_scene_file("/nonexistent/scene.json");
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("/nonexistent/scene.json"), HasSubstr("cannot open")));
  }
}

}  // namespace
}  // namespace boxwood
