// The binary against what an outside tester throws at it: scene files that
// are deep, long or point at devices (one line, exit 1, at once), budgets that
// are not finite and positive, a server asked for tiles at many zooms (its
// memory stays under the bound docs/SERVE.md gives), and a server killed at
// random moments during edits (every acknowledged edit is there after the
// restart, and nothing that was not committed is ever served).
#include <arpa/inet.h>
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "frontend/parse_values.h"
#include "service/serve_limits.h"
#include "tests/sanitizer_allowance.h"
#include "tests/serve_process.h"
#include "tests/store_support.h"

namespace boxwood {
namespace {

using nlohmann::json;
using test::ServeProcess;
using ::testing::HasSubstr;

using test::kSanitizerAllowanceKb;

void expect_refused_at_once(const test::TempDir& d, const std::vector<std::string>& args,
                            const std::string& what) {
  auto start = std::chrono::steady_clock::now();
  test::CliRun r = test::run_boxwood(args, d);
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(r.exited) << "killed by a signal: " << args[1];
  EXPECT_EQ(r.code, 1) << args[1];
  EXPECT_THAT(r.err, HasSubstr(what));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_LT(s, 20) << args[1];
}

std::string nested_groups(int n) {
  std::string open, close;
  for (int i = 0; i < n; ++i) {
    open += R"({"type":"group","children":[)";
    close += "]}";
  }
  return R"({"root":[)" + open + R"({"type":"box","size":[1,1,1]})" + close + "]}";
}

TEST(Hostile, ScenesThatCrashedOrHungAreRefusedWithOneLine) {
  test::TempDir d;
  std::ofstream(d.path("deep.json")) << nested_groups(100000);
  std::ofstream(d.path("zero.json")) << R"({"root": [{"type": "bezier", "file": "/dev/zero"}]})";
  std::ofstream(d.path("far.json"))
      << R"({"root": [{"type": "box", "size": [1, 1, 1]}, {"type": "box", "size": [1, 1, 1],
            "transform": [{"translate": [1e39, 0, 0]}]}]})";
  for (const char* cmd : {"info", "render"}) {
    std::vector<std::string> out;
    if (std::string(cmd) == "render") out = {"-o", d.path("x.png"), "--size", "16x16"};
    auto with = [&](const std::string& f) {
      std::vector<std::string> a = {cmd, d.path(f)};
      a.insert(a.end(), out.begin(), out.end());
      return a;
    };
    expect_refused_at_once(d, with("deep.json"), "nested deeper than 512 levels");
    expect_refused_at_once(d, with("zero.json"), "/dev/zero: the patch file is not a regular file");
    expect_refused_at_once(d, with("far.json"), "the scene reaches 1e39 from the origin");
  }
  expect_refused_at_once(d, {"info", "/dev/zero"}, "the scene file is not a regular file");
}

TEST(Hostile, BudgetsMustBeFiniteAndPositive) {
  for (const char* mb : {"inf", "1e309", "nan", "-1", "0"}) {
    test::TempDir d;
    test::CliRun r = test::run_boxwood(
        {"render", "builtin:teapot", "-o", d.path("t.png"), "--size", "8x8", "--cache-mb", mb}, d);
    EXPECT_NE(r.code, 0) << mb;
    EXPECT_THAT(r.err, HasSubstr("--cache-mb")) << mb;
    test::CliRun s =
        test::run_boxwood({"serve", "builtin:teapot", "--port", "0", "--cache-mb", mb}, d);
    EXPECT_NE(s.code, 0) << mb;
    EXPECT_THAT(s.err, HasSubstr("--cache-mb")) << mb;
  }
}

// With the default flags, the service's memory is bounded by them: the
// teapot's expansions at zoom 1 to 5 grew a server from 40 MB to 3 GB when the
// default working set was unlimited; now they stay under the budget. The bound
// is docs/SERVE.md's: base + scenes x --cache-mb + --tile-cache-mb (+ slack
// for the renders in flight and the allocator).
TEST(ServeMemory, TilesAtManyZoomsStayUnderTheDefaultBound) {
  ServeProcess server({"builtin:teapot"});
  auto http = server.client();
  const long base_kb = 256 * 1024;
  const long bound_kb = base_kb + static_cast<long>(kDefaultCacheMB) * 1024 +
                        static_cast<long>(ServeLimits{}.tile_cache_bytes >> 10) +
                        kSanitizerAllowanceKb;
  long peak = 0;
  for (int z = 1; z <= 5; ++z) {
    int n = 1 << z;
    std::string tile = "/api/scenes/teapot/views/default/tiles/" + std::to_string(z) + "/" +
                       std::to_string(n / 2 - 1) + "/" + std::to_string(n / 2) + ".png";
    auto r = http->Get(tile.c_str());
    ASSERT_TRUE(r) << tile;
    EXPECT_EQ(r->status, 200) << tile;
    peak = std::max(peak, server.rss_kb());
    EXPECT_LT(peak, bound_kb) << "after zoom " << z;
  }
  auto m = http->Get("/metrics");
  ASSERT_TRUE(m);
  EXPECT_THAT(m->body, HasSubstr("boxwood_working_set_evictions_total"));
  std::printf("serve teapot, zoom 1-5: peak RSS %ld MB (bound %ld MB)\n", peak / 1024,
              bound_kb / 1024);
}

// The generation and one terminal's material as a fresh SQLite connection
// sees them after recovering the file (the sqlite3 shell rolls a hot journal
// back): the committed state, from a tool that shares no code with ours.
uint64_t committed_generation(const std::string& db) {
  std::string cmd = "sqlite3 '" + db + "' \"SELECT value FROM meta WHERE key='generation'\"";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  char buf[64] = {};
  size_t n = std::fread(buf, 1, sizeof buf - 1, p);
  ::pclose(p);
  return std::stoull(std::string(buf, n));
}

// Returns once a database file in the store's folder has changed while its
// rollback journal is there: inside a commit, between SQLite's writing of the
// new pages and its deleting of the journal (the moment a reader of that file
// alone would see an edit that is not committed, or half of it). The server
// edits a copy beside the store and renames it over the store, so the file
// may be the copy. Gives up after `limit`.
void kill_inside_a_commit(const std::string& db, std::chrono::seconds limit) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::path(db).parent_path();
  auto end = std::chrono::steady_clock::now() + limit;
  std::map<std::string, fs::file_time_type> seen;  // files with a journal: time when first seen
  std::error_code ec;
  while (std::chrono::steady_clock::now() < end) {
    for (const auto& e : fs::directory_iterator(folder, ec)) {
      std::string name = e.path().string();
      if (!name.ends_with("-journal")) continue;
      std::string file = name.substr(0, name.size() - 8);
      fs::file_time_type t = fs::last_write_time(file, ec);
      if (ec) continue;
      auto [it, fresh] = seen.emplace(file, t);
      if (!fresh && it->second != t) return;
    }
  }
}

// A journal or an unfinished copy left in the store's folder.
bool edit_left_behind(const std::string& db) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(db).parent_path(), ec)) {
    std::string name = e.path().filename().string();
    if (name.ends_with("-journal") || name.find(".tmp-") != std::string::npos) return true;
  }
  return false;
}

// Kills the server while a client edits, many times: at random moments, and
// (every other time) inside a commit, where the file already holds pages of an
// edit that is not committed until its journal is gone. After
// each kill the store (copied aside with its journal, recovered by SQLite's own
// shell) holds every acknowledged edit and at most the one in flight; the
// restarted server serves exactly that generation and that edit's material.
TEST(ServeCrash, KillsDuringEditsServeOnlyCommittedStates) {
  test::TempDir d;
  std::string db = d.path("town.db"), token = d.path("token");
  ASSERT_EQ(test::run_boxwood({"build", "builtin:city?unique=1", "-o", db}, d).code, 0);
  std::ofstream(token) << "test-token-0123456789abcdef\n";
  const std::string auth = "Bearer test-token-0123456789abcdef";

  // A terminal to edit: down the first edges from the root.
  uint64_t terminal = 0;
  {
    ServeProcess s({"town=" + db, "--token-file", token});
    auto http = s.client();
    std::string id = "root";
    for (int i = 0; i < 64 && !terminal; ++i) {
      auto r = http->Get(("/api/scenes/town/nodes/" + id).c_str());
      ASSERT_TRUE(r && r->status == 200);
      json n = json::parse(r->body);
      if (n["kind"] == "terminal") {
        terminal = n["id"];
      } else {
        id = std::to_string(n["edges"][0]["child"].get<uint64_t>());
      }
    }
  }
  ASSERT_NE(terminal, 0u);
  const std::string node = "/api/scenes/town/nodes/" + std::to_string(terminal);

  std::filesystem::create_directories(d.path("truth"));
  std::mt19937 rng(16);
  std::map<uint64_t, int> material_of;  // generation -> the material its edit set
  uint64_t acknowledged = committed_generation(db);
  int kills = 0, hot = 0;
  std::atomic<int> edits{0};
  for (int round = 0; round < 25; ++round) {
    auto server = std::make_unique<ServeProcess>(
        std::vector<std::string>{"town=" + db, "--token-file", token});
    auto http = server->client();
    // What it serves before any edit: exactly what was committed.
    auto r = http->Get("/api/scenes/town");
    ASSERT_TRUE(r && r->status == 200);
    uint64_t served = json::parse(r->body)["generation"];
    ASSERT_EQ(served, acknowledged) << "the restarted server serves another state than the "
                                       "committed one (after kill "
                                    << kills << ")";
    auto nr = http->Get(node.c_str());
    ASSERT_TRUE(nr && nr->status == 200);
    if (material_of.count(served)) {
      EXPECT_EQ(json::parse(nr->body)["material"].get<int>(), material_of[served]) << served;
    }
    acknowledged = served;

    std::atomic<bool> stop{false};
    std::atomic<int> in_flight{-1};
    std::thread editor([&] {
      auto c = server->client();
      c->set_read_timeout(5, 0);
      for (int k = 0; !stop; ++k) {
        int m = k % 2;
        in_flight = m;
        httplib::Headers h = {{"Authorization", auth}};
        auto res = c->Patch(node.c_str(), h, json{{"material", m}}.dump(), "application/json");
        if (!res || res->status != 200) break;
        uint64_t g = json::parse(res->body)["generation"];
        material_of[g] = m;
        acknowledged = std::max(acknowledged, g);
        ++edits;
      }
    });
    if (round % 2 == 0) {
      // Two edits acknowledged in every such round, however slow the build
      // (TSan made 11 in 25 rounds on a loaded machine), then a random moment.
      const int before = edits;
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
      while (edits < before + 2 && std::chrono::steady_clock::now() < give_up)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      std::this_thread::sleep_for(std::chrono::milliseconds(100 + rng() % 900));
    } else {
      kill_inside_a_commit(db, std::chrono::seconds(3));
    }
    ::kill(server->pid(), SIGKILL);
    ++kills;
    stop = true;
    editor.join();
    server->stop();  // reaps it
    if (edit_left_behind(db)) ++hot;

    // The truth, from a copy recovered by SQLite's shell.
    std::filesystem::copy_file(db, d.path("truth/copy.db"),
                               std::filesystem::copy_options::overwrite_existing);
    std::filesystem::remove(d.path("truth/copy.db-journal"));
    if (std::filesystem::exists(db + "-journal"))
      std::filesystem::copy_file(db + "-journal", d.path("truth/copy.db-journal"));
    uint64_t truth = committed_generation(d.path("truth/copy.db"));
    ASSERT_GE(truth, acknowledged) << "an acknowledged edit was lost";
    ASSERT_LE(truth, acknowledged + 1) << "more than the edit in flight was committed";
    if (truth == acknowledged + 1) material_of[truth] = in_flight;
    acknowledged = truth;
  }
  std::printf(
      "%d kills during %d acknowledged edits, %d left an edit unfinished; last generation %llu\n",
      kills, edits.load(), hot, static_cast<unsigned long long>(acknowledged));
  EXPECT_GT(edits, kills) << "too few edits between kills to test anything";
  EXPECT_GT(hot, 0) << "no kill landed inside an edit";
  int orphans = 0;
  // A copy killed inside its commit leaves its SQLite journal beside it: one
  // orphan, two files.
  for (const auto& e : std::filesystem::directory_iterator(d.dir())) {
    std::string name = e.path().filename().string();
    bool journal = name.ends_with("-journal") || name.ends_with("-wal") || name.ends_with("-shm");
    if (name.find(".tmp-") != std::string::npos && !journal) ++orphans;
  }
  EXPECT_LE(orphans, 1) << "each edit removes the copies killed edits left";
  ServeProcess last({"town=" + db, "--token-file", token});
  auto r = last.client()->Get("/api/scenes/town");
  ASSERT_TRUE(r);
  EXPECT_EQ(json::parse(r->body)["generation"].get<uint64_t>(), acknowledged);
}

// A non-blocking TCP connection, under way, to the server on loopback from
// `source` (another address of 127/8, so that the test's own requests from
// 127.0.0.1 are another client).
int start_connect_from(const char* source, int port) {
  int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  ::inet_pton(AF_INET, source, &a.sin_addr);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return -1;
  a.sin_port = htons(static_cast<uint16_t>(port));
  ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 && errno != EINPROGRESS)
    return -1;
  return fd;
}

// Slowloris: more dripping connections than the server has workers (64),
// each sending one header line a second — inside the 5 s read timeout, so a
// per-read timeout never ends them. One client address gets 8 connections,
// the rest are refused at once (429, or a reset if the client's bytes crossed
// the close); the 8 are cut at the 3 s head deadline; /healthz from another
// address is answered promptly all along. Without the guard the drippers held
// every worker and /healthz waited behind them.
TEST(ServeSlowClients, DrippingHeadsAreCutAndHealthzIsAnswered) {
  const double deadline_s = 3;
  const int per_client = 8, n = 80;
  ServeProcess server({"builtin:teapot", "--head-deadline", "3", "--max-client-connections",
                       std::to_string(per_client)});
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  auto since_start = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  struct Drip {
    int fd = -1;
    double connected_at = -1, closed_at = -1;  // seconds after the start
    std::string got;
  };
  std::vector<Drip> drips(n);
  for (Drip& d : drips) {
    d.fd = start_connect_from("127.0.0.2", server.port());
    ASSERT_GE(d.fd, 0) << std::strerror(errno);
  }
  // Each connection drips from when it completes.
  std::atomic<bool> done{false};
  std::thread dripper([&] {
    for (int tick = 0; !done; ++tick) {
      for (Drip& d : drips) {
        if (d.closed_at >= 0) continue;
        if (d.connected_at < 0) {
          pollfd p{d.fd, POLLOUT, 0};
          int err = 0;
          socklen_t len = sizeof err;
          if (::poll(&p, 1, 0) != 1) continue;
          ::getsockopt(d.fd, SOL_SOCKET, SO_ERROR, &err, &len);
          if (err != 0) {  // refused before it was ever connected
            d.connected_at = d.closed_at = since_start();
            continue;
          }
          d.connected_at = since_start();
          const char head[] = "GET /healthz HTTP/1.1\r\nHost: x\r\n";
          ::send(d.fd, head, sizeof head - 1, MSG_NOSIGNAL);
        }
        char buf[512];
        ssize_t r;
        while ((r = ::recv(d.fd, buf, sizeof buf, 0)) > 0)
          d.got.append(buf, static_cast<size_t>(r));
        if (r == 0 || (r < 0 && errno != EAGAIN && errno != EWOULDBLOCK)) {
          d.closed_at = since_start();
          continue;
        }
        if (tick % 10 == 0) ::send(d.fd, "X-Drip: 1\r\n", 11, MSG_NOSIGNAL);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  auto http = server.client();
  http->set_read_timeout(10, 0);
  double worst = 0;
  int asked = 0, answered = 0;
  while (since_start() < 12) {
    double t0 = since_start();
    auto r = http->Get("/healthz");
    worst = std::max(worst, since_start() - t0);
    ++asked;
    if (r && r->status == 200) ++answered;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  done = true;
  dripper.join();
  int refused = 0, cut = 0;
  for (Drip& d : drips) {
    ::close(d.fd);
    if (d.connected_at < 0 || d.closed_at < 0) {
      ADD_FAILURE() << "a dripping connection was left open";
      continue;
    }
    double lived = d.closed_at - d.connected_at;
    if (lived < 1) {
      ++refused;
      if (!d.got.empty()) {
        EXPECT_THAT(d.got, HasSubstr("429 Too Many Requests"));
      }
    } else {
      ++cut;
      EXPECT_TRUE(d.got.empty()) << d.got;
      EXPECT_GE(lived, deadline_s - 0.3) << "cut before its deadline";
      EXPECT_LT(lived, deadline_s + 1.5) << "not cut at its head deadline";
    }
  }
  EXPECT_EQ(refused, n - per_client);
  EXPECT_EQ(cut, per_client);
  EXPECT_EQ(answered, asked);
  EXPECT_LT(worst, 1.0) << "/healthz waited behind the slow clients";
  auto m = http->Get("/metrics");
  ASSERT_TRUE(m);
  std::string line = m->body.substr(m->body.find("boxwood_connections_refused_total{"));
  EXPECT_THAT(m->body, HasSubstr("boxwood_connections_refused_total{reason=\"per_client\"} " +
                                 std::to_string(n - per_client)));
  EXPECT_THAT(m->body, HasSubstr("boxwood_connections_refused_total{reason=\"head_deadline\"} " +
                                 std::to_string(per_client)))
      << line.substr(0, line.find("# "));
  std::printf(
      "%d dripping connections: %d refused at once, %d cut at the %.0f s head deadline; "
      "/healthz answered %d of %d times, slowest %.3f s\n",
      n, refused, cut, deadline_s, answered, asked, worst);
}

// A head of many long header lines: each line is within the library's 8 KiB,
// their number was not bounded, so a client could fill memory for as long as
// its head deadline lasted. Past 64 KiB the connection is closed (400); a head
// just under it is answered.
TEST(ServeSlowClients, AHeadPastItsByteBoundIsClosed) {
  ServeProcess server({"builtin:teapot"});
  auto ask = [&](int lines) {
    int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(server.port()));
    ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    std::string head = "GET /healthz HTTP/1.1\r\nHost: x\r\n";
    for (int i = 0; i < lines; ++i) head += "X-Pad: " + std::string(8000, 'a') + "\r\n";
    head += "\r\n";
    size_t off = 0;
    while (off < head.size()) {
      ssize_t w = ::send(fd, head.data() + off, head.size() - off, MSG_NOSIGNAL);
      if (w <= 0) break;  // closed by the server
      off += static_cast<size_t>(w);
    }
    std::string got;
    char buf[4096];
    ssize_t r;
    while ((r = ::recv(fd, buf, sizeof buf, 0)) > 0) {
      got.append(buf, static_cast<size_t>(r));
      if (got.find("\r\n\r\n") != std::string::npos) break;
    }
    ::close(fd);
    return got;
  };
  EXPECT_THAT(ask(7), HasSubstr("200 OK"));  // 56 KB of header lines
  std::string big = ask(1000);               // 8 MB
  EXPECT_THAT(big, ::testing::Not(HasSubstr("200 OK"))) << big;
  auto m = server.client()->Get("/metrics");
  ASSERT_TRUE(m);
  EXPECT_THAT(m->body, HasSubstr("boxwood_connections_refused_total{reason=\"head_size\"} 1"));
  EXPECT_LT(server.rss_kb(), 200 * 1024 + kSanitizerAllowanceKb);
}

}  // namespace
}  // namespace boxwood
