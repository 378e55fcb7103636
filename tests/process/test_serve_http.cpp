// A real `boxwood serve` on a loopback port, spoken to over HTTP: every
// endpoint, ETags and 304, and bad requests of every kind (each a 4xx with a
// JSON error, after which the server keeps serving).
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "imageio/image_io.h"
#include "tests/serve_process.h"

namespace boxwood {
namespace {

using nlohmann::json;
using test::ServeProcess;

const char* kTile = "/api/scenes/city/views/default/tiles/2/1/1.png";

// One server for the whole suite: starting it loads the built-in scenes.
class ServeHttp : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_ = new ServeProcess({}); }
  static void TearDownTestSuite() {
    EXPECT_EQ(server_->stop(), 0) << "serve did not exit cleanly on SIGTERM";
    delete server_;
  }
  static ServeProcess* server_;
  std::unique_ptr<httplib::Client> http = server_->client();

  json get_json(const std::string& path, int want = 200) {
    auto r = http->Get(path.c_str());
    EXPECT_TRUE(r) << path;
    if (!r) return {};
    EXPECT_EQ(r->status, want) << path << ": " << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json") << path;
    return json::parse(r->body);
  }
};
ServeProcess* ServeHttp::server_ = nullptr;

// Raw bytes to the server, for requests httplib::Client will not make; the
// answer up to the connection's close (or 15 s: a TSan build on a loaded
// machine once took more than 3 s to answer the first).
std::string raw_exchange(int port, const std::string& request) {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return "<no connection>";
  timeval tv{15, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string out;
  char buf[4096];
  for (;;) {
    ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n == 0) {
      out += "<closed>";
      break;
    }
    if (n < 0) break;
    out.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  return out;
}

Image decode(const std::string& bytes, const std::string& ext) {
  std::string path =
      ::testing::TempDir() + "/serve_decode_" + std::to_string(::getpid()) + "." + ext;
  std::ofstream(path, std::ios::binary) << bytes;
  Image img = read_image(path);
  std::remove(path.c_str());
  return img;
}

TEST_F(ServeHttp, HealthzAndSceneList) {
  json h = get_json("/healthz");
  EXPECT_EQ(h["status"], "ok");
  json list = get_json("/api/scenes");
  bool city = false;
  for (const json& s : list["scenes"]) {
    if (s["name"] != "city") continue;
    city = true;
    EXPECT_GE(s["views"].size(), 1u);
    EXPECT_EQ(s["views"][0], "default");
  }
  EXPECT_TRUE(city) << list.dump();
}

TEST_F(ServeHttp, SceneMetadata) {
  json s = get_json("/api/scenes/city");
  EXPECT_EQ(s["name"], "city");
  EXPECT_EQ(s["generation"], 0);
  EXPECT_EQ(s["tile_size"], 256);
  EXPECT_EQ(s["max_zoom"], 30);
  EXPECT_GT(s["nodes"]["terminal_instanced"].get<uint64_t>(), 38000u);
  EXPECT_LT(s["nodes"]["terminal_stored"].get<uint64_t>(), 600u);
  ASSERT_GE(s["views"].size(), 1u);
  EXPECT_EQ(s["views"][0]["eye"].size(), 3u);
  EXPECT_GT(s["views"][0]["fov"].get<double>(), 0);
  EXPECT_LT(s["bounds"]["lo"][0].get<double>(), s["bounds"]["hi"][0].get<double>());
}

TEST_F(ServeHttp, TileIsAPngWithEtagAndCacheControl) {
  auto r = http->Get(kTile);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(r->get_header_value("Cache-Control"), "no-cache");
  std::string etag = r->get_header_value("ETag");
  EXPECT_TRUE(std::regex_match(etag, std::regex(R"("[0-9a-f]{16}-g0")"))) << etag;
  Image img = decode(r->body, "png");
  EXPECT_EQ(img.width, 256);
  EXPECT_EQ(img.height, 256);
  auto again = http->Get(kTile);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->body, r->body);
  EXPECT_EQ(again->get_header_value("ETag"), etag);
  auto other = http->Get("/api/scenes/city/views/default/tiles/2/2/1.png");
  ASSERT_TRUE(other);
  EXPECT_NE(other->get_header_value("ETag"), etag);
  auto jpg = http->Get("/api/scenes/city/views/default/tiles/2/1/1.jpg");
  auto exr = http->Get("/api/scenes/city/views/default/tiles/2/1/1.exr");
  ASSERT_TRUE(jpg && exr);
  EXPECT_EQ(jpg->get_header_value("Content-Type"), "image/jpeg");
  EXPECT_EQ(exr->get_header_value("Content-Type"), "image/x-exr");
  EXPECT_EQ(decode(exr->body, "exr").width, 256);
  for (const auto* x : {&jpg, &exr}) EXPECT_NE((*x)->get_header_value("ETag"), etag);
}

TEST_F(ServeHttp, MatchingIfNoneMatchGets304) {
  auto r = http->Get(kTile);
  ASSERT_TRUE(r);
  std::string etag = r->get_header_value("ETag");
  for (const std::string& inm : {etag, "W/" + etag, "\"nope\", " + etag, std::string("*")}) {
    auto c = http->Get(kTile, {{"If-None-Match", inm}});
    ASSERT_TRUE(c);
    EXPECT_EQ(c->status, 304) << inm;
    EXPECT_TRUE(c->body.empty());
    EXPECT_EQ(c->get_header_value("ETag"), etag);
  }
  auto miss = http->Get(kTile, {{"If-None-Match", "\"0000000000000000-g0\""}});
  ASSERT_TRUE(miss);
  EXPECT_EQ(miss->status, 200);
  EXPECT_EQ(miss->body, r->body);
}

TEST_F(ServeHttp, EmptyTilesShareOneCheapBody) {
  // The top corners of the default view at zoom 3 are sky.
  auto a = http->Get("/api/scenes/city/views/default/tiles/3/0/0.png");
  auto b = http->Get("/api/scenes/city/views/default/tiles/3/7/0.png");
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->status, 200);
  EXPECT_EQ(a->get_header_value("X-Boxwood-Tile"), "empty");
  EXPECT_EQ(b->get_header_value("X-Boxwood-Tile"), "empty");
  EXPECT_EQ(a->body, b->body);
  EXPECT_NE(a->get_header_value("ETag"), b->get_header_value("ETag"));
  EXPECT_LT(a->body.size(), 2000u);
  Image img = decode(a->body, "png");
  for (size_t i = 3; i < img.rgb.size(); ++i) EXPECT_EQ(img.rgb[i], img.rgb[i % 3]);
  auto c = http->Get("/api/scenes/city/views/default/tiles/3/0/0.png",
                     {{"If-None-Match", a->get_header_value("ETag")}});
  ASSERT_TRUE(c);
  EXPECT_EQ(c->status, 304);
}

TEST_F(ServeHttp, RenderOfAnyView) {
  auto r = http->Get("/api/scenes/city/render.png?w=96&h=64");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  Image img = decode(r->body, "png");
  EXPECT_EQ(img.width, 96);
  EXPECT_EQ(img.height, 64);
  auto custom = http->Get(
      "/api/scenes/city/render.exr?eye=-300,-400,200&look=0,0,0&up=0,0,1&fov=40&w=32&h=32&spp=2");
  ASSERT_TRUE(custom);
  ASSERT_EQ(custom->status, 200) << custom->body;
  EXPECT_EQ(decode(custom->body, "exr").width, 32);
  auto named = http->Get("/api/scenes/city/render.jpg?view=top&w=32&h=32");
  ASSERT_TRUE(named);
  EXPECT_EQ(named->status, 200);
  EXPECT_EQ(named->get_header_value("Content-Type"), "image/jpeg");
  auto other = http->Get("/api/scenes/city/render.png?w=96&h=64&fov=30");
  ASSERT_TRUE(other);
  EXPECT_NE(other->get_header_value("ETag"), r->get_header_value("ETag"));
  EXPECT_NE(other->body, r->body);
}

TEST_F(ServeHttp, StatsAndMetricsCountTheWork) {
  json before = get_json("/api/stats");
  auto r = http->Get("/api/scenes/city/render.png?w=40&h=30&fov=33");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  json after = get_json("/api/stats");
  EXPECT_EQ(after["renders"].get<uint64_t>(), before["renders"].get<uint64_t>() + 1);
  EXPECT_EQ(after["rays"]["primary"].get<uint64_t>(),
            before["rays"]["primary"].get<uint64_t>() + 40 * 30);
  for (const char* k : {"time_s", "box_tests", "nodes_visited", "uptime_s", "renders_in_flight"})
    EXPECT_TRUE(after.contains(k)) << k;
  for (const char* k : {"hits", "misses", "evictions", "store_reads", "store_bytes", "expansions",
                        "resident_bytes", "peak_bytes", "budget_bytes"})
    EXPECT_TRUE(after["cache"].contains(k)) << k;
  EXPECT_TRUE(after["scenes"]["city"]["nodes"].contains("terminal_instanced"));

  auto m = http->Get("/metrics");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->status, 200);
  EXPECT_EQ(m->get_header_value("Content-Type"), "text/plain; version=0.0.4; charset=utf-8");
  // Every line is a comment or `name{labels} value`, and the histogram is cumulative.
  std::regex sample(R"(([a-z_]+)(\{[^}]*\})? (-?[0-9.e+-]+|\+Inf))");
  std::istringstream lines(m->body);
  std::string line;
  double last_bucket = -1, count = -1;
  bool saw_tile = false;
  while (std::getline(lines, line)) {
    if (line.rfind("# HELP ", 0) == 0 || line.rfind("# TYPE ", 0) == 0) continue;
    std::smatch s;
    ASSERT_TRUE(std::regex_match(line, s, sample)) << line;
    if (s[1] == "boxwood_render_seconds_bucket") {
      double v = std::stod(s[3]);
      EXPECT_GE(v, last_bucket) << line;
      last_bucket = v;
    }
    if (s[1] == "boxwood_render_seconds_count") count = std::stod(s[3]);
    if (line.rfind("boxwood_http_requests_total{route=\"render\",status=\"200\"}", 0) == 0)
      saw_tile = true;
  }
  EXPECT_GE(count, 1);
  EXPECT_EQ(last_bucket, count);
  EXPECT_TRUE(saw_tile) << m->body;
  for (const char* name : {"boxwood_renders_in_flight ", "boxwood_tile_cache_hits_total ",
                           "boxwood_working_set_resident_bytes{scene=\"city\"} "})
    EXPECT_NE(m->body.find(name), std::string::npos) << name;
}

TEST_F(ServeHttp, ViewerPageAndLeaflet) {
  auto page = http->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(page->body.find("/leaflet/leaflet.js"), std::string::npos);
  for (const char* path : {"/viewer/viewer.js", "/viewer/viewer.css", "/leaflet/leaflet.js",
                           "/leaflet/leaflet.css", "/leaflet/images/layers.png"}) {
    auto r = http->Get(path);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << path;
    EXPECT_GT(r->body.size(), 100u) << path;
  }
}

struct Bad {
  const char* method;
  std::string path;
  int status;
};

TEST_F(ServeHttp, BadRequestsGetJsonErrorsAndTheServerKeepsServing) {
  const std::string t = "/api/scenes/city/views/default/tiles/";
  const std::vector<Bad> bad = {
      {"GET", t + "a/0/0.png", 400},
      {"GET", t + "2/x/0.png", 400},
      {"GET", t + "2/0/1e3.png", 400},
      {"GET", t + "-1/0/0.png", 400},
      {"GET", t + "2/-1/0.png", 400},
      {"GET", t + "2/0/-0.png", 400},
      {"GET", t + "2/0/%2B1.png", 400},
      {"GET", t + "2/4/0.png", 404},
      {"GET", t + "2/0/4.png", 404},
      {"GET", t + "31/0/0.png", 404},
      {"GET", t + "99999999999999999999/0/0.png", 400},
      {"GET", t + "2/0/0.gif", 404},
      {"GET", t + "2/0/0.png?spp=4", 400},
      {"GET", "/api/scenes/nowhere", 404},
      {"GET", "/api/scenes/nowhere/views/default/tiles/0/0/0.png", 404},
      {"GET", "/api/scenes/city/views/nowhere/tiles/0/0/0.png", 404},
      {"GET", "/api/scenes/../../etc/passwd", 404},
      {"GET", "/api/scenes/%2e%2e/%2e%2e/etc/passwd", 404},
      {"GET", "/api/scenes/city/views/..%2f..%2f..%2fetc/tiles/0/0/0.png", 404},
      {"GET", "/leaflet/../../../../etc/passwd", 404},
      {"GET", "/leaflet/%2e%2e/%2e%2e/%2e%2e/etc/passwd", 404},
      {"GET", "/viewer/..%2findex.html", 404},
      {"GET", "/api/scenes/city/render.png?w=100000", 400},
      {"GET", "/api/scenes/city/render.png?w=4096&h=4096", 400},
      {"GET", "/api/scenes/city/render.png?h=0", 400},
      {"GET", "/api/scenes/city/render.png?spp=65", 400},
      {"GET", "/api/scenes/city/render.png?spp=-1", 400},
      {"GET", "/api/scenes/city/render.png?w=abc", 400},
      {"GET", "/api/scenes/city/render.png?fov=180", 400},
      {"GET", "/api/scenes/city/render.png?fov=nan", 400},
      {"GET", "/api/scenes/city/render.png?eye=1,2", 400},
      {"GET", "/api/scenes/city/render.png?eye=0,0,0&look=0,0,0", 400},
      {"GET", "/api/scenes/city/render.png?lod=-1", 400},
      {"GET", "/api/scenes/city/render.png?view=nowhere", 404},
      {"GET", "/api/scenes/city/render.png?w=8&w=9", 400},
      {"GET", "/api/scenes/city/render.png?bogus=1", 400},
      {"GET", "/nowhere", 404},
      {"PUT", "/api/scenes", 405},
      {"DELETE", "/healthz", 405},
      {"POST", "/api/scenes/city/views/default/tiles/0/0/0.png", 405},
      {"PATCH", "/", 405},
      {"OPTIONS", "/api/stats", 405},
  };
  for (const Bad& b : bad) {
    httplib::Request req;
    req.method = b.method;
    req.path = b.path;
    if (b.method != std::string("GET") && b.method != std::string("OPTIONS")) req.body = "{}";
    auto r = http->send(req);
    ASSERT_TRUE(r) << b.method << " " << b.path;
    EXPECT_EQ(r->status, b.status) << b.method << " " << b.path << ": " << r->body;
    json body = json::parse(r->body, nullptr, false);
    EXPECT_TRUE(body.is_object() && body["error"].is_string())
        << b.method << " " << b.path << ": " << r->body;
    if (b.status == 405) {
      EXPECT_FALSE(r->get_header_value("Allow").empty());
    }
  }
  EXPECT_EQ(get_json("/healthz")["status"], "ok");
}

TEST_F(ServeHttp, RawProtocolAbuseIsRefusedAndClosed) {
  int port = server_->port();
  struct Case {
    std::string request;
    std::string status;
  };
  const std::vector<Case> cases = {
      // cpp-httplib 0.11 would read these bodies without any limit.
      {"POST /api/scenes/city/nodes HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n"
       "10\r\nAAAAAAAAAAAAAAAA\r\n",
       "411"},
      {"POST /api/scenes/city/nodes HTTP/1.1\r\nHost: x\r\n\r\n{}", "411"},
      {"POST /api/scenes/city/nodes HTTP/1.1\r\nHost: x\r\nContent-Length: 99999999999\r\n\r\n{",
       "413"},
      {"POST /api/scenes/city/nodes HTTP/1.1\r\nHost: x\r\nContent-Length: 12abc\r\n\r\n{}", "400"},
      {"POST /api/scenes/city/nodes HTTP/1.1\r\nHost: x\r\nContent-Length: 2\r\n"
       "Content-Encoding: gzip\r\n\r\n{}",
       "415"},
      {"GET /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\n\r\nAAAAA", "400"},
  };
  for (const Case& c : cases) {
    std::string answer = raw_exchange(port, c.request);
    EXPECT_EQ(answer.substr(0, 12), "HTTP/1.1 " + c.status) << c.request << "\n---\n" << answer;
    EXPECT_NE(answer.find("{\"error\":"), std::string::npos) << answer;
    EXPECT_NE(answer.find("<closed>"), std::string::npos) << "connection left open: " << answer;
  }
  // Many overlapping ranges would make one copy of the body per range.
  std::string range = raw_exchange(
      port,
      "GET /healthz HTTP/1.1\r\nHost: x\r\nRange: bytes=0-,0-,0-,0-\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(range.substr(0, 12), "HTTP/1.1 416") << range;
  EXPECT_NE(range.find("Content-Length: 0\r\n"), std::string::npos) << range;
  // A request line the library cannot parse, and a CR LF smuggled into the path.
  EXPECT_EQ(raw_exchange(port, "BREW /pot HTTP/1.1\r\n\r\n").substr(0, 12), "HTTP/1.1 400");
  std::string crlf = raw_exchange(
      port, "GET /api/scenes/%0d%0aX-Injected:%20yes HTTP/1.1\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(crlf.substr(0, 12), "HTTP/1.1 404") << crlf;
  EXPECT_EQ(crlf.find("\r\nX-Injected"), std::string::npos) << crlf;
  EXPECT_EQ(get_json("/healthz")["status"], "ok");
}

TEST(ServeCli, RefusesBadFlagsWithOneLine) {
  for (const char* args :
       {"--port 70000", "--max-renders 0", "--tile-spp 0", "--deadline -1",
        "--token-file /nonexistent/token", "builtin:nowhere", "/nonexistent/scene.json",
        "bad*name=builtin:city", "a=builtin:city a=builtin:city"}) {
    std::string out =
        ::testing::TempDir() + "/serve_cli_err_" + std::to_string(::getpid()) + ".txt";
    std::string cmd = std::string(BOXWOOD_BIN) + " serve --port 0 " + args + " >/dev/null 2>" + out;
    int status = std::system(cmd.c_str());
    EXPECT_NE(status, 0) << args;
    std::ifstream in(out);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_FALSE(text.empty()) << args;
    EXPECT_LE(std::count(text.begin(), text.end(), '\n'), 2) << args << ": " << text;
  }
}

TEST(ServeCli, NamesScenesAndServesOnlyThose) {
  ServeProcess s({"mini=builtin:city?size=1", "builtin:city"});
  auto http = s.client();
  auto r = http->Get("/api/scenes");
  ASSERT_TRUE(r);
  json list = json::parse(r->body);
  std::vector<std::string> names;
  for (const json& x : list["scenes"]) names.push_back(x["name"]);
  EXPECT_EQ(names, (std::vector<std::string>{"city", "mini"}));
  EXPECT_EQ(s.stop(), 0);
}

}  // namespace
}  // namespace boxwood
