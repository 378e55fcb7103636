// Three `boxwood serve` replicas of one store on loopback behind a real nginx
// started from the repository's configuration (docker/nginx-conf.sh): tiles
// through nginx are the replicas' own bytes, each tile always on the same
// replica, a killed replica's tiles move and the others stay, a cached tile
// is served without a render, an edit on the primary reaches every replica
// and the cache at once, and no replica ever mixes two generations.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <thread>

#include "tests/command_run.h"
#include "tests/serve_process.h"

extern char** environ;

namespace boxwood {
namespace {

using nlohmann::json;
using test::ServeProcess;
namespace fs = std::filesystem;

const char* kNginx = "/usr/sbin/nginx";
const char* kToken = "test-token-0123456789abcdef";

// A loopback port nobody listens on now.
int free_port() {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t n = sizeof a;
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(fd);
  return ntohs(a.sin_port);
}

bool accepts(int port) {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

// The last address of X-Boxwood-Upstream ("a, b" when nginx tried a first).
std::string upstream(const httplib::Result& r) {
  std::string u = r->get_header_value("X-Boxwood-Upstream");
  size_t comma = u.rfind(", ");
  return comma == std::string::npos ? u : u.substr(comma + 2);
}

// A metric's value in a replica's /metrics text (0 when absent).
double metric(const std::string& text, const std::string& sample) {
  size_t at = text.find("\n" + sample + " ");
  return at == std::string::npos ? 0 : std::stod(text.substr(at + sample.size() + 2));
}

class ServeReplicas : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::access(kNginx, X_OK) != 0)
      GTEST_SKIP() << "nginx is not installed (tools/setup.sh installs it)";
    dir_ = fs::temp_directory_path() /
           ("boxwood_replicas_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    // nginx's workers may run as another user: they must reach the prefix.
    ::chmod(dir_.c_str(), 0755);
    db_ = path("town.db");
    test::CliRun b = test::run_boxwood("build builtin:city -o " + db_, dir_.string());
    ASSERT_EQ(b.code, 0) << b.err;
    std::ofstream(path("token")) << kToken << "\n";
    for (int k = 0; k < 3; ++k) {
      std::vector<std::string> args = {"town=" + db_, "--replica", "r" + std::to_string(k)};
      for (const std::string& f : serve_flags()) args.push_back(f);
      if (k == 0) args.insert(args.end(), {"--token-file", path("token")});
      replicas_.push_back(std::make_unique<ServeProcess>(args));
    }
    start_nginx();
  }

  // More flags for every replica.
  virtual std::vector<std::string> serve_flags() const { return {}; }

  void TearDown() override {
    if (nginx_ > 0) {
      ::kill(nginx_, SIGTERM);
      ::waitpid(nginx_, nullptr, 0);
    }
    replicas_.clear();
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  void start_nginx() {
    fs::create_directories(path("nginx"));
    ::chmod(path("nginx").c_str(), 0755);
    port_ = free_port();
    std::string cmd = "bash " + std::string(BOXWOOD_SOURCE_DIR) +
                      "/docker/nginx-conf.sh --listen " + "127.0.0.1:" + std::to_string(port_) +
                      " --workers 1";
    for (const auto& r : replicas_) cmd += " 127.0.0.1:" + std::to_string(r->port());
    cmd += " >" + path("nginx/nginx.conf");
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::vector<std::string> args = {kNginx,
                                     "-p",
                                     path("nginx"),
                                     "-c",
                                     path("nginx/nginx.conf"),
                                     "-e",
                                     path("nginx/error.log"),
                                     "-g",
                                     "daemon off;"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ASSERT_EQ(posix_spawn(&nginx_, kNginx, nullptr, nullptr, argv.data(), environ), 0);
    for (int i = 0; i < 500 && !accepts(port_); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_TRUE(accepts(port_)) << "nginx did not start: " << test::slurp(path("nginx/error.log"));
  }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::unique_ptr<httplib::Client> front() const {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", port_);
    c->set_read_timeout(60, 0);
    return c;
  }
  std::string address(int k) const { return "127.0.0.1:" + std::to_string(replicas_[k]->port()); }
  std::string metrics(int k) const { return replicas_[k]->client()->Get("/metrics")->body; }

  // The 16 tiles of zoom 2 of the town's default view: each a render.
  static std::vector<std::string> tiles() { return zoom_tiles(2, 4, 4); }
  // 200 tiles of the sky at zoom 8 (empty, so cheap): for where tiles go.
  static std::vector<std::string> sky() { return zoom_tiles(8, 50, 4); }
  static std::vector<std::string> zoom_tiles(int z, int across, int down) {
    std::vector<std::string> out;
    for (int y = 0; y < down; ++y)
      for (int x = 0; x < across; ++x)
        out.push_back("/api/scenes/town/views/default/tiles/" + std::to_string(z) + "/" +
                      std::to_string(x) + "/" + std::to_string(y) + ".png");
    return out;
  }

  fs::path dir_;
  std::string db_;
  std::vector<std::unique_ptr<ServeProcess>> replicas_;
  pid_t nginx_ = -1;
  int port_ = 0;
};

TEST_F(ServeReplicas, TilesThroughNginxAreTheReplicasOwnAndAlwaysOnOneReplica) {
  auto http = front();
  for (const std::string& t : tiles()) {
    auto r = http->Get(t.c_str());
    ASSERT_TRUE(r && r->status == 200) << t;
    EXPECT_EQ(r->get_header_value("X-Cache-Status"), "MISS") << t;
    std::string name = r->get_header_value("X-Boxwood-Replica");
    ASSERT_TRUE(name.size() == 2 && name[1] >= '0' && name[1] <= '2') << name;
    EXPECT_EQ(address(name[1] - '0'), upstream(r)) << "the header names the replica nginx asked";
    // Every replica's own answer: the same bytes, the same tag.
    for (int k = 0; k < 3; ++k) {
      auto own = replicas_[k]->client()->Get(t.c_str());
      ASSERT_TRUE(own && own->status == 200);
      EXPECT_EQ(own->body, r->body) << t << " from r" << k;
      EXPECT_EQ(own->get_header_value("ETag"), r->get_header_value("ETag")) << t;
    }
  }
  // Where tiles go: each always to the same replica, and each replica a share.
  std::map<std::string, int> share;
  for (const std::string& t : sky()) {
    auto r = http->Get(t.c_str());
    ASSERT_TRUE(r && r->status == 200) << t;
    std::string home = upstream(r);
    share[home]++;
    for (int again = 0; again < 2; ++again) {
      auto s = http->Get(t.c_str());
      ASSERT_TRUE(s && s->status == 200);
      EXPECT_EQ(upstream(s), home) << t << ": the same tile, the same replica";
      EXPECT_EQ(s->body, r->body);
    }
  }
  EXPECT_EQ(share.size(), 3u) << "every replica has a share of the tiles";
  for (const auto& [who, n] : share) EXPECT_GE(n, 30) << who << " of 200";
}

TEST_F(ServeReplicas, ACachedTileIsServedByNginxWithoutARender) {
  auto http = front();
  for (const std::string& t : tiles()) ASSERT_EQ(http->Get(t.c_str())->status, 200);
  std::vector<std::string> before;
  for (int k = 0; k < 3; ++k) before.push_back(metrics(k));
  for (const std::string& t : tiles()) {
    auto r = http->Get(t.c_str());
    ASSERT_TRUE(r && r->status == 200);
    EXPECT_EQ(r->get_header_value("X-Cache-Status"), "REVALIDATED") << t;
  }
  double renders = 0, not_modified = 0;
  for (int k = 0; k < 3; ++k) {
    std::string after = metrics(k);
    renders += metric(after, "boxwood_render_seconds_count") -
               metric(before[k], "boxwood_render_seconds_count");
    std::string s304 = "boxwood_http_requests_total{route=\"tile\",status=\"304\"}";
    not_modified += metric(after, s304) - metric(before[k], s304);
  }
  EXPECT_EQ(renders, 0) << "no replica rendered a cached tile";
  EXPECT_EQ(not_modified, 16) << "each use was revalidated by its ETag (304)";
}

TEST_F(ServeReplicas, AfterAnEditOnThePrimaryNoReplicaOrCacheServesTheOldTile) {
  auto http = front();
  std::map<std::string, std::string> old_body;
  for (const std::string& t : tiles()) {
    auto r = http->Get(t.c_str());
    ASSERT_EQ(r->status, 200);
    ASSERT_TRUE(r->get_header_value("ETag").ends_with("-g0\""));
    old_body[t] = r->body;
  }
  json root = json::parse(http->Get("/api/scenes/town/nodes/root")->body);
  std::string district = std::to_string(root["edges"][0]["child"].get<uint64_t>());
  auto edit = http->Patch(("/api/scenes/town/nodes/" + district).c_str(),
                          {{"Authorization", std::string("Bearer ") + kToken}},
                          R"({"place": [1,0,0,0, 0,1,0,0, 0,0,1,60]})", "application/json");
  ASSERT_TRUE(edit);
  ASSERT_EQ(edit->status, 200) << edit->body;
  EXPECT_EQ(upstream(edit), address(0)) << "edits go to the primary";
  EXPECT_EQ(json::parse(edit->body)["generation"], 1);
  // At once, through nginx and from every replica: generation 1, one picture.
  int changed = 0;
  for (const std::string& t : tiles()) {
    auto r = http->Get(t.c_str());
    ASSERT_EQ(r->status, 200);
    EXPECT_TRUE(r->get_header_value("ETag").ends_with("-g1\"")) << t;
    EXPECT_NE(r->get_header_value("X-Cache-Status"), "REVALIDATED") << t << ": not the old one";
    changed += r->body != old_body[t];
    for (int k = 0; k < 3; ++k) {
      auto own = replicas_[k]->client()->Get(t.c_str());
      EXPECT_TRUE(own->get_header_value("ETag").ends_with("-g1\"")) << t << " r" << k;
      EXPECT_EQ(own->body, r->body) << t << " r" << k;
    }
  }
  EXPECT_GE(changed, 2) << "the district moved in the picture";
  // The new tile is the edited store's picture, as the command line renders it.
  const std::string t = "/api/scenes/town/views/default/tiles/2/2/2.png";
  test::CliRun cli = test::run_boxwood(
      "render " + db_ + " --size 256x256 --window 1024,1024,512,512 -o " + path("t.png"),
      dir_.string());
  ASSERT_EQ(cli.code, 0) << cli.err;
  EXPECT_EQ(http->Get(t.c_str())->body, test::slurp(path("t.png")));
  // The replicas' generation, as each reports it.
  for (int k = 0; k < 3; ++k)
    EXPECT_NE(metrics(k).find("boxwood_scene_generation{scene=\"town\"} 1\n"), std::string::npos);
}

TEST_F(ServeReplicas, AKilledReplicasTilesMoveAndTheOthersStay) {
  auto http = front();
  std::map<std::string, std::string> home, body;
  std::vector<std::string> all = sky();
  for (const std::string& t : tiles()) all.push_back(t);
  for (const std::string& t : all) {
    auto r = http->Get(t.c_str());
    ASSERT_EQ(r->status, 200);
    home[t] = upstream(r);
    body[t] = r->body;
  }
  const std::string gone = address(2);
  ::kill(replicas_[2]->pid(), SIGKILL);
  int moved = 0, stayed = 0;
  for (const std::string& t : all) {
    auto r = http->Get(t.c_str());
    ASSERT_TRUE(r && r->status == 200) << t;
    EXPECT_EQ(r->body, body[t]) << t;
    if (home[t] == gone) {
      EXPECT_NE(upstream(r), gone) << t;
      moved++;
      // And it stays where it moved.
      EXPECT_EQ(upstream(http->Get(t.c_str())), upstream(r)) << t;
    } else {
      EXPECT_EQ(upstream(r), home[t]) << t << ": a live replica's tile does not move";
      stayed++;
    }
  }
  EXPECT_GE(moved, 30) << "of 216";
  EXPECT_GE(stayed, 100) << "of 216";
}

TEST_F(ServeReplicas, EachReplicasHealthAndMetricsAreReachable) {
  auto http = front();
  for (int k = 0; k < 3; ++k) {
    auto h = http->Get(("/replicas/" + std::to_string(k) + "/healthz").c_str());
    ASSERT_TRUE(h);
    EXPECT_EQ(h->status, 200);
    EXPECT_EQ(h->get_header_value("X-Boxwood-Replica"), "r" + std::to_string(k));
    auto m = http->Get(("/replicas/" + std::to_string(k) + "/metrics").c_str());
    EXPECT_EQ(m->status, 200);
    EXPECT_NE(m->body.find("boxwood_http_requests_total"), std::string::npos);
    EXPECT_EQ(m->get_header_value("X-Boxwood-Replica"), "r" + std::to_string(k));
  }
  ::kill(replicas_[1]->pid(), SIGKILL);
  EXPECT_EQ(http->Get("/replicas/1/healthz")->status, 502) << "a dead replica is seen as one";
  EXPECT_EQ(http->Get("/replicas/0/healthz")->status, 200);
  EXPECT_EQ(http->Get("/replicas/2/metrics")->status, 200);
  EXPECT_EQ(http->Get("/healthz")->status, 200) << "the front stays healthy";
}

// Replicas whose working set holds almost nothing: every render reads its
// clusters from the store, edits or not.
class ServeReplicasReadingTheStore : public ServeReplicas {
  std::vector<std::string> serve_flags() const override { return {"--cache-mb", "0.02"}; }
};

// Readers of two replicas and of nginx while the primary moves a district
// back and forth: every image is exactly the picture of the generation its
// ETag names (state A for even, B for odd), never a mixture or an error.
TEST_F(ServeReplicasReadingTheStore, NeverAMixOfTwoGenerations) {
  const std::string img = "/api/scenes/town/render.png?view=overview&w=48&h=32";
  auto http = front();
  json root = json::parse(http->Get("/api/scenes/town/nodes/root")->body);
  std::string node =
      "/api/scenes/town/nodes/" + std::to_string(root["edges"][1]["child"].get<uint64_t>());
  httplib::Headers auth = {{"Authorization", std::string("Bearer ") + kToken}};
  auto move = [&](int z) {
    std::string body = "{\"place\": [1,0,0,0, 0,1,0,0, 0,0,1," + std::to_string(z) + "]}";
    auto r = http->Patch(node.c_str(), auth, body, "application/json");
    ASSERT_TRUE(r && r->status == 200);
  };
  std::string a = http->Get(img.c_str())->body;
  move(80);
  std::string b = http->Get(img.c_str())->body;
  ASSERT_NE(a, b);
  std::atomic<bool> done{false};
  std::atomic<int> checked{0}, bad{0};
  std::vector<std::thread> readers;
  for (int who : {1, 2, -1})
    readers.emplace_back([&, who] {
      auto c = who < 0 ? front() : replicas_[who]->client();
      while (!done) {
        auto r = c->Get(img.c_str());
        std::smatch m;
        std::string tag = r ? r->get_header_value("ETag") : "";
        if (!r || r->status != 200 || !std::regex_search(tag, m, std::regex(R"(-g(\d+)\")"))) {
          bad++;
          continue;
        }
        if (r->body != (std::stoi(m[1]) % 2 == 1 ? b : a)) bad++;
        checked++;
      }
    });
  for (int i = 0; i < 16; ++i) move(i % 2 == 0 ? -80 : 80);
  done = true;
  for (auto& t : readers) t.join();
  EXPECT_EQ(bad, 0);
  EXPECT_GT(checked, 16);
}

}  // namespace
}  // namespace boxwood
