// The structure editor over HTTP, on a real store: walking the hierarchy,
// edits that bump the generation (so the old ETag no longer matches and the
// tile changes), the token checks, bad bodies, and readers during edits.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "tests/serve_process.h"

namespace boxwood {
namespace {

using nlohmann::json;
using test::ServeProcess;

const char* kToken = "test-token-0123456789abcdef";
const char* kTile = "/api/scenes/town/views/default/tiles/0/0/0.png";

std::string temp(const std::string& name) {
  return ::testing::TempDir() + "/serve_editor_" + std::to_string(::getpid()) + "_" + name;
}

// A fresh store of the built-in city for each test, served as "town".
class ServeEditor : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string cmd = std::string(BOXWOOD_BIN) + " build builtin:city -o " + db_ + " >/dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    std::ofstream(token_) << kToken << "\n";
    server_ = std::make_unique<ServeProcess>(
        std::vector<std::string>{"town=" + db_, "builtin:city", "--token-file", token_});
    http = server_->client();
  }
  void TearDown() override {
    EXPECT_EQ(server_->stop(), 0);
    std::remove(db_.c_str());
    std::remove(token_.c_str());
  }

  httplib::Result send(const char* method, const std::string& path, const json& body = nullptr,
                       const char* token = kToken) {
    httplib::Request req;
    req.method = method;
    req.path = path;
    if (!body.is_null()) {
      req.body = body.dump();
      req.set_header("Content-Type", "application/json");
    }
    if (token) req.set_header("Authorization", std::string("Bearer ") + token);
    return http->send(req);
  }
  json ok(const char* method, const std::string& path, const json& body = nullptr, int want = 200) {
    auto r = send(method, path, body);
    EXPECT_TRUE(r) << method << " " << path;
    if (!r) return {};
    EXPECT_EQ(r->status, want) << method << " " << path << ": " << r->body;
    return json::parse(r->body, nullptr, false);
  }
  json node(const std::string& id) { return ok("GET", "/api/scenes/town/nodes/" + id); }
  uint64_t generation() { return ok("GET", "/api/scenes/town")["generation"].get<uint64_t>(); }

  std::string db_ = temp("town.db"), token_ = temp("token");
  std::unique_ptr<ServeProcess> server_;
  std::unique_ptr<httplib::Client> http;
};

json translate(double x, double y, double z) {
  return json::array({1, 0, 0, x, 0, 1, 0, y, 0, 0, 1, z});
}

TEST_F(ServeEditor, WalksTheHierarchyDownToATerminal) {
  json top = ok("GET", "/api/scenes/town/nodes");
  EXPECT_TRUE(top["editable"].get<bool>());
  uint64_t root = top["root"]["child"];
  json n = node("root");
  EXPECT_EQ(n["id"], root);
  EXPECT_EQ(n["kind"], "interior");
  EXPECT_EQ(n["half"], top["root"]["child_half"]);
  int depth = 0;
  while (n["kind"] == "interior") {
    ASSERT_FALSE(n["edges"].empty());
    const json& e = n["edges"][0];
    EXPECT_EQ(e["to_child"].size(), 12u);
    json child = node(std::to_string(e["child"].get<uint64_t>()));
    EXPECT_EQ(child["half"], e["child_half"]);  // the edge's copy of the child's box
    n = child;
    ASSERT_LT(++depth, 50);
  }
  EXPECT_EQ(n["kind"], "terminal");
  EXPECT_EQ(n["normal"].size(), 3u);
  EXPECT_TRUE(n.contains("material"));
  EXPECT_GE(depth, 3);
  ok("GET", "/api/scenes/town/nodes/999999999", nullptr, 404);
  ok("GET", "/api/scenes/town/nodes/abc", nullptr, 400);
  ok("GET", "/api/scenes/nowhere/nodes/root", nullptr, 404);
  // Built-in scenes can be walked too (but not edited).
  EXPECT_EQ(ok("GET", "/api/scenes/city/nodes/root")["kind"], "interior");
}

TEST_F(ServeEditor, AnEditBumpsTheGenerationAndChangesTheTile) {
  auto before = http->Get(kTile);
  ASSERT_TRUE(before);
  std::string etag = before->get_header_value("ETag");
  EXPECT_TRUE(etag.ends_with("-g0\"")) << etag;
  uint64_t district = node("root")["edges"][0]["child"];
  json r = ok("PATCH", "/api/scenes/town/nodes/" + std::to_string(district),
              {{"place", translate(0, 0, 60)}});
  EXPECT_EQ(r["generation"], 1);
  EXPECT_EQ(generation(), 1u);
  // The old tag no longer matches: a new tile, different bytes, a -g1 tag.
  auto after = http->Get(kTile, {{"If-None-Match", etag}});
  ASSERT_TRUE(after);
  EXPECT_EQ(after->status, 200);
  EXPECT_NE(after->body, before->body);
  EXPECT_TRUE(after->get_header_value("ETag").ends_with("-g1\""));
  json list = ok("GET", "/api/scenes");
  for (const json& s : list["scenes"])
    if (s["name"] == "town") {
      EXPECT_EQ(s["generation"], 1);
    }
  auto m = http->Get("/metrics");
  ASSERT_TRUE(m);
  EXPECT_NE(m->body.find("boxwood_scene_generation{scene=\"town\"} 1\n"), std::string::npos);
  // Moving it back restores the picture exactly (a new generation, the old bytes).
  ok("PATCH", "/api/scenes/town/nodes/" + std::to_string(district),
     {{"place", translate(0, 0, -60)}});
  auto back = http->Get(kTile);
  ASSERT_TRUE(back);
  EXPECT_TRUE(back->get_header_value("ETag").ends_with("-g2\""));
  EXPECT_EQ(back->body, before->body);
}

TEST_F(ServeEditor, CreatesPlacesAndDeletesNodesAndEdges) {
  json root = node("root");
  std::string root_id = std::to_string(root["id"].get<uint64_t>());
  double top = root["half"][2];
  // A new terminal: a 40 m cube-ish point-box, placed 200 m above the root's box.
  json made = ok(
      "POST", "/api/scenes/town/nodes",
      {{"kind", "terminal"}, {"half", {20, 20, 20}}, {"normal", {0, 0, 1}}, {"material", 0}}, 201);
  uint64_t id = made["id"];
  EXPECT_EQ(made["generation"], 1);
  json leaf = node(std::to_string(id));
  EXPECT_EQ(leaf["kind"], "terminal");
  auto before = http->Get("/api/scenes/town/render.png?view=overview&w=64&h=48");
  json added = ok("POST", "/api/scenes/town/nodes/" + root_id + "/edges",
                  {{"child", id}, {"place", translate(0, 0, top + 200)}}, 201);
  size_t index = added["index"];
  EXPECT_EQ(index, root["edges"].size());
  // The root's box grew to hold it, and the root edge's copy with it.
  json grown = node("root");
  EXPECT_GE(grown["half"][2].get<double>(), top + 200 + 20 - 1e-6);
  EXPECT_EQ(ok("GET", "/api/scenes/town/nodes")["root"]["child_half"], grown["half"]);
  auto with = http->Get("/api/scenes/town/render.png?view=overview&w=64&h=48");
  ASSERT_TRUE(before && with);
  EXPECT_NE(with->body, before->body);
  // A node still referenced cannot be deleted; an edge back up would be a cycle.
  ok("DELETE", "/api/scenes/town/nodes/" + std::to_string(id), nullptr, 409);
  uint64_t district = root["edges"][0]["child"];
  ok("POST", "/api/scenes/town/nodes/" + std::to_string(district) + "/edges",
     {{"child", root["id"]}, {"to_child", translate(0, 0, 0)}}, 409);
  ok("POST", "/api/scenes/town/nodes/" + std::to_string(id) + "/edges",
     {{"child", district}, {"to_child", translate(0, 0, 0)}}, 400);  // a terminal has no edges
  // An interior node over the new leaf, re-transforming an edge, then undoing it all.
  json group =
      ok("POST", "/api/scenes/town/nodes",
         {{"kind", "interior"}, {"edges", {{{"child", id}, {"place", translate(5, 0, 0)}}}}}, 201);
  EXPECT_EQ(node(std::to_string(group["id"].get<uint64_t>()))["edges"].size(), 1u);
  ok("PATCH", "/api/scenes/town/nodes/" + root_id + "/edges/" + std::to_string(index),
     {{"place", translate(0, 0, top + 400)}});
  EXPECT_GE(node("root")["half"][2].get<double>(), top + 400);
  ok("DELETE", "/api/scenes/town/nodes/" + std::to_string(group["id"].get<uint64_t>()));
  ok("DELETE", "/api/scenes/town/nodes/" + root_id + "/edges/" + std::to_string(index));
  ok("DELETE", "/api/scenes/town/nodes/" + std::to_string(id));
  ok("GET", "/api/scenes/town/nodes/" + std::to_string(id), nullptr, 404);
  ok("DELETE", "/api/scenes/town/nodes/" + root_id + "/edges/" + std::to_string(index), nullptr,
     404);
  EXPECT_EQ(node("root")["edges"].size(), root["edges"].size());
  // Removing the edge refitted the root's box back down: the picture is the original.
  auto after = http->Get("/api/scenes/town/render.png?view=overview&w=64&h=48");
  ASSERT_TRUE(after);
  EXPECT_EQ(after->body, before->body);
  EXPECT_EQ(generation(), 7u);  // seven edits; the refused ones changed nothing
}

TEST_F(ServeEditor, MutationsNeedTheToken) {
  std::string path =
      "/api/scenes/town/nodes/" + std::to_string(node("root")["edges"][0]["child"].get<uint64_t>());
  json body = {{"place", translate(0, 0, 1)}};
  auto none = send("PATCH", path, body, nullptr);
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 401);
  EXPECT_TRUE(json::parse(none->body)["error"].is_string());
  auto wrong = send("PATCH", path, body, "test-token-0123456789abcdeX");
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 401);
  auto prefix = send("PATCH", path, body, "test-token");
  ASSERT_TRUE(prefix);
  EXPECT_EQ(prefix->status, 401);
  for (const char* m : {"POST", "DELETE"}) {
    auto r = send(m, m == std::string("POST") ? "/api/scenes/town/nodes" : path, body, nullptr);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 401) << m;
  }
  // A built-in scene is no store; nothing changed anywhere.
  ok("PATCH", "/api/scenes/city/nodes/1", body, 409);
  EXPECT_EQ(generation(), 0u);
}

TEST(ServeEditorOff, WithoutATokenFileTheEditorIsOff) {
  std::string db = temp("off.db");
  ASSERT_EQ(
      std::system(
          (std::string(BOXWOOD_BIN) + " build builtin:city -o " + db + " >/dev/null").c_str()),
      0);
  ServeProcess s({"town=" + db});
  auto http = s.client();
  httplib::Headers auth = {{"Authorization", std::string("Bearer ") + kToken}};
  auto r = http->Patch("/api/scenes/town/nodes/65537", auth,
                       "{\"place\":[1,0,0,0,0,1,0,0,0,0,1,1]}", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  auto scene = http->Get("/api/scenes/town");
  ASSERT_TRUE(scene);
  EXPECT_FALSE(json::parse(scene->body)["editable"].get<bool>());
  EXPECT_EQ(s.stop(), 0);
  std::remove(db.c_str());
}

TEST_F(ServeEditor, BadBodiesAre400s) {
  std::string node_path =
      "/api/scenes/town/nodes/" + std::to_string(node("root")["edges"][0]["child"].get<uint64_t>());
  struct Case {
    const char* method;
    std::string path, body;
    int status;
  };
  const std::vector<Case> cases = {
      {"PATCH", node_path, "{\"place\": [1,0,0", 400},
      {"PATCH", node_path, "[1, 2, 3]", 400},
      {"PATCH", node_path, "\"text\"", 400},
      {"PATCH", node_path, "{}", 400},
      {"PATCH", node_path, "{\"place\": [1,0,0,0]}", 400},
      {"PATCH", node_path, "{\"place\": [0,0,0,0,0,0,0,0,0,0,0,0]}", 400},
      {"PATCH", node_path, "{\"place\": [1,0,0,0,0,1,0,0,0,0,1,\"x\"]}", 400},
      {"PATCH", node_path, "{\"place\": [1,0,0,0,0,1,0,0,0,0,1,1e400]}", 400},
      {"PATCH", node_path, "{\"place\": [1,0,0,0,0,1,0,0,0,0,1,0], \"extra\": 1}", 400},
      {"PATCH", node_path, "{\"material\": -1}", 400},
      {"PATCH", node_path, "{\"material\": 0}", 400},  // not a terminal
      {"POST", "/api/scenes/town/nodes", "{\"kind\": \"deferred\"}", 400},
      {"POST", "/api/scenes/town/nodes", "{\"kind\": \"terminal\", \"half\": [1,1,1]}", 400},
      {"POST", "/api/scenes/town/nodes",
       "{\"kind\": \"terminal\", \"half\": [1,1,1], \"normal\": [0,0,0], \"material\": 0}", 400},
      {"POST", "/api/scenes/town/nodes",
       "{\"kind\": \"terminal\", \"half\": [1,1,1], \"normal\": [0,0,1], \"material\": 999}", 400},
      {"POST", "/api/scenes/town/nodes", "{\"kind\": \"interior\", \"edges\": []}", 400},
      {"POST", "/api/scenes/town/nodes",
       "{\"kind\": \"interior\", \"edges\": [{\"child\": 123456789, \"to_child\": "
       "[1,0,0,0,0,1,0,0,0,0,1,0]}]}",
       404},
      {"POST", node_path + "/edges", "{\"child\": 65536}", 400},
      {"PATCH", node_path + "/edges/999", "{\"to_child\": [1,0,0,0,0,1,0,0,0,0,1,0]}", 404},
      {"PATCH", node_path + "/edges/x", "{\"to_child\": [1,0,0,0,0,1,0,0,0,0,1,0]}", 400},
      {"DELETE", node_path + "/edges/-1", "", 400},
      {"PATCH", "/api/scenes/town/nodes/123456789", "{\"place\": [1,0,0,0,0,1,0,0,0,0,1,0]}", 404},
      {"PATCH", node_path, "{\"place\": [" + std::string(70000, ' ') + "]}", 413},
  };
  for (const Case& c : cases) {
    httplib::Request req;
    req.method = c.method;
    req.path = c.path;
    req.body = c.body;
    req.set_header("Authorization", std::string("Bearer ") + kToken);
    auto r = http->send(req);
    ASSERT_TRUE(r) << c.method << " " << c.path << " " << c.body.substr(0, 80);
    EXPECT_EQ(r->status, c.status)
        << c.method << " " << c.path << " " << c.body.substr(0, 80) << ": " << r->body;
    json j = json::parse(r->body, nullptr, false);
    EXPECT_TRUE(j.is_object() && j["error"].is_string()) << r->body;
    http = server_->client();  // a refused body may close the connection
  }
  EXPECT_EQ(generation(), 0u);
  EXPECT_EQ(http->Get("/healthz")->status, 200);
}

// Readers racing an editor that moves a district back and forth: every
// image they get is exactly the picture of state A or of state B, the one its
// generation says, never a mixture or an error.
TEST_F(ServeEditor, ConcurrentReadersNeverSeeHalfAnEdit) {
  const std::string img = "/api/scenes/town/render.png?view=overview&w=48&h=32";
  std::string district = std::to_string(node("root")["edges"][1]["child"].get<uint64_t>());
  auto a = http->Get(img.c_str());
  ok("PATCH", "/api/scenes/town/nodes/" + district, {{"place", translate(0, 0, 80)}});
  auto b = http->Get(img.c_str());
  ASSERT_TRUE(a && b);
  ASSERT_NE(a->body, b->body);
  std::atomic<bool> done{false};
  std::atomic<int> checked{0}, bad{0};
  std::vector<std::thread> readers;
  for (int t = 0; t < 3; ++t)
    readers.emplace_back([&] {
      auto c = server_->client();
      while (!done) {
        auto r = c->Get(img.c_str());
        if (!r || r->status != 200) {
          bad++;
          continue;
        }
        std::smatch m;
        std::string tag = r->get_header_value("ETag");
        if (!std::regex_search(tag, m, std::regex(R"(-g(\d+)\")"))) {
          bad++;
          continue;
        }
        bool state_b = std::stoi(m[1]) % 2 == 1;
        if (r->body != (state_b ? b->body : a->body)) bad++;
        checked++;
      }
    });
  for (int i = 0; i < 20; ++i)
    ok("PATCH", "/api/scenes/town/nodes/" + district,
       {{"place", translate(0, 0, i % 2 == 0 ? -80 : 80)}});
  done = true;
  for (auto& t : readers) t.join();
  EXPECT_EQ(bad, 0);
  EXPECT_GT(checked, 20);
  EXPECT_EQ(generation(), 21u);
}

}  // namespace
}  // namespace boxwood
