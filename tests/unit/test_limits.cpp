// What a scene file can make large is bounded (scenes/scene_limits.h, "Limits"
// in scenes/README.md): deep nesting, long definition chains, many materials
// or definitions, large polygons and files that are not regular files are each
// refused at once with one line naming the limit, and a scene at the limits
// still renders (the tracer's recursion stays inside the stack).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <filesystem>

#include "core/reference.h"
#include "core/trace.h"
#include "scenes/scene_json.h"
#include "scenes/scene_limits.h"
#include "tests/mesh_support.h"

namespace boxwood {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

const auto kOneLine = Not(HasSubstr("\n"));

// The error of loading `text`, and that it came at once (the cases below used
// to hang or take minutes).
std::string error_of(const std::string& text, const std::string& dir = ".") {
  auto start = std::chrono::steady_clock::now();
  std::string out = "(accepted)";
  try {
    load_scene_text(text, "scene.json", dir);
  } catch (const SceneError& e) {
    out = e.what();
  }
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(s, 10) << "took " << s << " s: " << out;
  return out;
}

const char* kBox = R"({"type": "box", "size": [1, 1, 1]})";

std::string nested_groups(int n) {
  std::string open, close;
  for (int i = 0; i < n; ++i) {
    open += R"({"type": "group", "children": [)";
    close += "]}";
  }
  return R"({"root": [)" + open + kBox + close + "]}";
}

// d0 a box, d(i) a group of d(i-1); the root refers to the last.
std::string chain(int n) {
  std::string defs = std::string(R"("d0": )") + kBox;
  for (int i = 1; i < n; ++i)
    defs += ", \"d" + std::to_string(i) + R"(": {"type": "group", "children": [{"ref": "d)" +
            std::to_string(i - 1) + "\"}]}";
  return R"({"definitions": {)" + defs + R"(}, "root": [{"ref": "d)" + std::to_string(n - 1) +
         "\"}]}";
}

TEST(SceneLimits, DeepInlineNestingIsRefused) {
  // 100,000 nested groups crashed (SIGSEGV), 20,000 did not finish.
  for (int n : {100000, 20000, 300})
    EXPECT_THAT(error_of(nested_groups(n)),
                AllOf(HasSubstr("scene.json: "), HasSubstr("nested deeper than"),
                      HasSubstr("Limits"), kOneLine))
        << n;
}

TEST(SceneLimits, LongDefinitionChainsAreRefused) {
  // A chain of 100,000 definitions crashed after ~17 s.
  EXPECT_THAT(error_of(chain(100000)), AllOf(HasSubstr("more than 10000 keys"), kOneLine));
  EXPECT_THAT(
      error_of(chain(limits::kNesting + 1)),
      AllOf(HasSubstr("definitions.d0: definitions nested deeper than 256 levels"), kOneLine));
}

// A ray down the deepest scene the limits allow: the fast tracer and the
// brute-force reference both reach the box at the bottom (under ASan too,
// whose frames are larger).
TEST(SceneLimits, ASceneAtTheNestingLimitRenders) {
  for (const std::string& text : {chain(limits::kNesting), nested_groups(limits::kNesting - 2)}) {
    Scene s = load_scene_text(text, "scene.json", ".");
    TraceCounters counters;
    Tracer tracer(s, counters);
    Ray r{{0.2, 0.1, 10}, {0, 0, -1}};
    Hit h = tracer.nearest(RayType::Primary, r, 0, kInfinity, {});
    ASSERT_TRUE(h.found());
    EXPECT_DOUBLE_EQ(h.t, 9.5);
    EXPECT_GE(counters.max_depth, limits::kNesting - 2);
    EXPECT_DOUBLE_EQ(ReferenceTracer(s).nearest(r, 0, kInfinity).t, 9.5);
  }
}

TEST(SceneLimits, ManyMaterialsAndDefinitionsAreRefused) {
  // 100,000 materials took 17.6 s to be accepted.
  std::string mats;
  for (int i = 0; i < 100000; ++i) mats += (i ? ", \"m" : "\"m") + std::to_string(i) + "\": {}";
  EXPECT_THAT(error_of(R"({"materials": {)" + mats + R"(}, "root": [)" + kBox + "]}"),
              AllOf(HasSubstr("more than 10000 keys"), kOneLine));
  mats.clear();
  for (int i = 0; i < limits::kMaterials; ++i)
    mats += (i ? ", \"m" : "\"m") + std::to_string(i) + "\": {}";
  EXPECT_THAT(error_of(R"({"materials": {)" + mats + R"(}, "root": [)" + kBox + "]}"),
              AllOf(HasSubstr("more materials than the limit of 10000"), kOneLine));
  std::string lights;
  for (int i = 0; i <= limits::kLights; ++i)
    lights += (i ? "," : "") + std::string(R"({"position": [1, 2, 3]})");
  EXPECT_THAT(error_of(R"({"root": [)" + std::string(kBox) + R"(], "lights": [)" + lights + "]}"),
              AllOf(HasSubstr("lights: more lights than the limit of 256"), kOneLine));
}

TEST(SceneLimits, LargePolygonsAreRefused) {
  // A polygon of 200,000 points did not finish within 60 s.
  for (int n : {200000, limits::kPolygonPoints + 1}) {
    std::string pts;
    for (int i = 0; i < n; ++i) {
      double a = 2 * 3.141592653589793 * i / n;
      pts += (i ? ", [" : "[") + std::to_string(std::cos(a)) + ", " + std::to_string(std::sin(a)) +
             ", 0]";
    }
    EXPECT_THAT(error_of(R"({"root": [{"type": "polygon", "points": [)" + pts + "]}]}"),
                AllOf(HasSubstr("more than"), kOneLine))
        << n;
  }
}

TEST(SceneLimits, DevicesAndFifosAreRefusedAtOnce) {
  // A bezier whose file is /dev/zero read forever; a FIFO would wait for a writer.
  std::string fifo = (test::temp_dir() / "patches.bpt").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& f : {std::string("/dev/zero"), fifo, test::temp_dir().string()})
    EXPECT_THAT(error_of(R"({"root": [{"type": "bezier", "file": ")" + f + "\"}]}"),
                AllOf(HasSubstr(f + ": the patch file is "), kOneLine));
  for (const char* type : {"mesh"})
    EXPECT_THAT(error_of(std::string(R"({"root": [{"type": ")") + type +
                         R"(", "file": "/dev/zero.obj"}]})"),
                AllOf(HasSubstr("/dev/zero.obj"), kOneLine));
  test::write_file("dev.obj", "mtllib /dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_THAT(
      error_of(R"({"root": [{"type": "mesh", "file": "dev.obj"}]})", test::temp_dir().string()),
      AllOf(HasSubstr("/dev/zero: the material file is not a regular file"), kOneLine));
  try {
    load_scene_file("/dev/zero");
    ADD_FAILURE() << "accepted";
  } catch (const SceneError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/dev/zero: the scene file is not a regular file"));
  }
}

TEST(SceneLimits, PatchFilesCannotClaimMorePatchesThanTheLimit) {
  test::write_file("many.bpt", "2000000\n3 3\n");
  EXPECT_THAT(
      error_of(R"({"root": [{"type": "bezier", "file": "many.bpt"}]})", test::temp_dir().string()),
      AllOf(HasSubstr("from 1 to 1000000"), kOneLine));
  // A claim within the limit but past the file's end fails at its end.
  test::write_file("short.bpt", "1000000\n3 3\n");
  EXPECT_THAT(
      error_of(R"({"root": [{"type": "bezier", "file": "short.bpt"}]})", test::temp_dir().string()),
      AllOf(HasSubstr("unexpected end of file"), kOneLine));
}

TEST(SceneValidation, CyclesAnywhereAreRefused) {
  // A cycle that nothing references was accepted; the docs forbid any cycle.
  EXPECT_THAT(error_of(R"({"definitions": {
      "a": {"type": "group", "children": [{"ref": "b"}]},
      "b": {"type": "group", "children": [{"type": "group", "children": [{"ref": "a"}]}]}},
      "root": [{"type": "box", "size": [1, 1, 1]}]})"),
              AllOf(HasSubstr("a cycle"), kOneLine));
  EXPECT_THAT(error_of(R"({"definitions": {"a": {"type": "group", "children": [{"ref": "a"}]}},
      "root": [{"type": "box", "size": [1, 1, 1]}]})"),
              AllOf(HasSubstr("definitions.a: refers to itself"), kOneLine));
  // So is a reference to nothing, referenced or not.
  EXPECT_THAT(error_of(R"({"definitions": {"a": {"type": "group", "children": [{"ref": "zz"}]}},
      "root": [{"type": "box", "size": [1, 1, 1]}]})"),
              AllOf(HasSubstr("unknown definition 'zz'"), kOneLine));
}

TEST(SceneValidation, ColoursAndCoefficientsAreBounded) {
  // A light colour of 1e39 rendered +Inf pixels.
  for (const char* c : {"[1e39, 1, 1]", "[-1, 1, 1]", "[1e7, 0, 0]"})
    EXPECT_THAT(
        error_of(std::string(R"({"root": [{"type": "box", "size": [1, 1, 1]}],
        "lights": [{"position": [1, 2, 3], "color": )") +
                 c + "}]}"),
        AllOf(HasSubstr("lights[0].color: colour components must be from 0 to 1e6"), kOneLine))
        << c;
  EXPECT_THAT(error_of(R"({"materials": {"m": {"reflect": 1e300}},
      "root": [{"type": "box", "size": [1, 1, 1]}]})"),
              AllOf(HasSubstr("coefficients must be from 0 to 1000"), kOneLine));
  EXPECT_THAT(error_of(R"({"materials": {"m": {"shininess": -1}},
      "root": [{"type": "box", "size": [1, 1, 1]}]})"),
              AllOf(HasSubstr("shininess"), kOneLine));
  EXPECT_THAT(
      error_of(R"({"background": [1e300, 0, 0], "root": [{"type": "box", "size": [1, 1, 1]}]})"),
      AllOf(HasSubstr("background: colour components"), kOneLine));
}

}  // namespace
}  // namespace boxwood
