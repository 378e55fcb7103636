// End to end: the viewer at / in headless Chromium (Debian's chromium and
// chromium-driver, installed by tools/setup.sh), driven over WebDriver. Load the
// page, click zoom-in several levels, and check that tiles of the deeper levels
// arrived, that the working-set chart draws and updates after a pan, and that
// the screenshot shows a picture, not a blank page.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "imageio/image_io.h"
#include "tests/serve_process.h"

namespace boxwood {
namespace {

using nlohmann::json;
using test::ServeProcess;

int free_port() {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

std::string base64_decode(const std::string& in) {
  std::string out;
  int bits = 0, value = 0;
  for (char c : in) {
    int d = c >= 'A' && c <= 'Z'   ? c - 'A'
            : c >= 'a' && c <= 'z' ? c - 'a' + 26
            : c >= '0' && c <= '9' ? c - '0' + 52
            : c == '+'             ? 62
            : c == '/'             ? 63
                                   : -1;
    if (d < 0) continue;
    value = value << 6 | d;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((value >> bits) & 0xFF));
    }
  }
  return out;
}

// chromedriver on a free port, and one browser session through it.
class Browser {
 public:
  Browser() : port_(free_port()), profile_(make_profile()) {
    std::string port_flag = "--port=" + std::to_string(port_);
    char* argv[] = {const_cast<char*>("/usr/bin/chromedriver"), port_flag.data(), nullptr};
    if (posix_spawn(&pid_, argv[0], nullptr, nullptr, argv, environ) != 0)
      throw std::runtime_error("cannot start chromedriver");
    http_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
    http_->set_read_timeout(120, 0);
    for (int i = 0; i < 200; ++i) {
      auto r = http_->Get("/status");
      if (r && r->status == 200 && json::parse(r->body)["value"]["ready"] == true) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    json args = json::array({"--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                             "--no-first-run", "--disable-background-networking",
                             "--disable-component-update", "--disable-sync",
                             "--window-size=1100,800", "--user-data-dir=" + profile_});
    json caps = {{"capabilities",
                  {{"alwaysMatch",
                    {{"browserName", "chrome"},
                     {"goog:chromeOptions", {{"binary", "/usr/bin/chromium"}, {"args", args}}}}}}}};
    json s = call("POST", "/session", caps);
    session_ = s["sessionId"].get<std::string>();
  }
  ~Browser() {
    if (!session_.empty()) http_->Delete(("/session/" + session_).c_str());
    ::kill(pid_, SIGTERM);
    int status;
    ::waitpid(pid_, &status, 0);
    std::error_code ec;
    std::filesystem::remove_all(profile_, ec);
  }

  json call(const std::string& method, const std::string& path, const json& body = json::object()) {
    httplib::Result r = method == "GET"
                            ? http_->Get(path.c_str())
                            : http_->Post(path.c_str(), body.dump(), "application/json");
    if (!r) throw std::runtime_error("chromedriver did not answer " + path);
    json j = json::parse(r->body);
    if (r->status != 200) throw std::runtime_error("chromedriver: " + path + ": " + r->body);
    return j["value"];
  }
  json session(const std::string& method, const std::string& what,
               const json& body = json::object()) {
    return call(method, "/session/" + session_ + what, body);
  }
  json script(const std::string& js) {
    return session("POST", "/execute/sync", {{"script", js}, {"args", json::array()}});
  }
  // Polls `js` (returning true or false) until true or `seconds` pass.
  bool wait_for(const std::string& js, double seconds) {
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      if (script(js) == true) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }

 private:
  static std::string make_profile() {
    std::string t = ::testing::TempDir() + "/boxwood_chromium_XXXXXX";
    if (!::mkdtemp(t.data())) throw std::runtime_error("mkdtemp failed");
    return t;
  }
  int port_;
  std::string profile_;
  pid_t pid_ = -1;
  std::unique_ptr<httplib::Client> http_;
  std::string session_;
};

TEST(ServeViewer, ZoomsInThroughTheTilePyramidInHeadlessChromium) {
  ASSERT_TRUE(std::filesystem::exists("/usr/bin/chromium") &&
              std::filesystem::exists("/usr/bin/chromedriver"))
      << "headless Chromium is missing: run tools/setup.sh (chromium, chromium-driver)";
  ServeProcess server({"builtin:city"});
  Browser b;
  b.session("POST", "/url", {{"url", server.url() + "/"}});
  ASSERT_TRUE(b.wait_for("return !!window.boxwood && window.boxwood.loaded >= 4;", 60))
      << b.script("return document.getElementById('status').textContent;");
  EXPECT_EQ(b.script("return window.boxwood.map.getZoom();"), 1);
  // The view picker lists the scene's views.
  EXPECT_GE(b.script("return document.getElementById('view').options.length;").get<int>(), 2);
  for (int zoom = 2; zoom <= 5; ++zoom) {
    json el = b.session("POST", "/element",
                        {{"using", "css selector"}, {"value", ".leaflet-control-zoom-in"}});
    std::string id = el.begin().value().get<std::string>();
    b.session("POST", "/element/" + id + "/click");
    ASSERT_TRUE(
        b.wait_for("const b = window.boxwood; return b.map.getZoom() === " + std::to_string(zoom) +
                       " && b.maxZoomLoaded === " + std::to_string(zoom) + ";",
                   60))
        << "no tiles of zoom " << zoom << ": "
        << b.script("return [window.boxwood.map.getZoom(), window.boxwood.maxZoomLoaded];").dump();
  }
  // Let the deepest level finish, then the stats panel must show the work.
  b.wait_for("return document.querySelectorAll('.leaflet-tile-loaded').length >= 6;", 30);
  // At least the first view's tiles and one tile of each deeper level; how many
  // more Leaflet keeps depends on timing (it cancels tiles it zoomed past).
  b.wait_for("return window.boxwood.loaded >= 8;", 30);
  json state = b.script("const b = window.boxwood; return {loaded: b.loaded, errors: b.errors};");
  EXPECT_GE(state["loaded"].get<int>(), 8) << state.dump();
  EXPECT_EQ(state["errors"].get<int>(), 0) << state.dump();
  EXPECT_TRUE(b.wait_for("return document.querySelectorAll('#stats tr').length > 5;", 10));

  // The live chart of the working set draws (its canvas has ink), has points
  // of residency and of tile render times, and gains render times after a pan.
  ASSERT_TRUE(
      b.wait_for("const c = window.boxwood.chart; return !!c && "
                 "c.data.datasets[0].data.length >= 2 && window.boxwood.tileTimes >= 4;",
                 30))
      << b.script(
              "const c = window.boxwood.chart; return c ? c.data.datasets.map(d => "
              "d.data.length) : 'no chart';")
             .dump();
  EXPECT_GT(b.script("const c = document.getElementById('chart'); const d = c.getContext('2d')"
                     ".getImageData(0, 0, c.width, c.height).data; let ink = 0; for (let i = 3; "
                     "i < d.length; i += 4) ink += d[i] > 0; return ink;")
                .get<int>(),
            500)
      << "the chart's canvas is blank";
  int times = b.script("return window.boxwood.tileTimes;").get<int>();
  b.script("window.boxwood.map.panBy([700, 500], {animate: false}); return 0;");
  EXPECT_TRUE(b.wait_for("return window.boxwood.tileTimes > " + std::to_string(times) + ";", 60))
      << "no new tile render times after a pan";

  // The server saw tile requests of zoom 5.
  auto http = server.client();
  auto m = http->Get("/metrics");
  ASSERT_TRUE(m);
  EXPECT_NE(m->body.find("boxwood_http_requests_total{route=\"tile\",status=\"200\"}"),
            std::string::npos);

  // The screenshot is a picture: the map area has many distinct colours, real
  // contrast and no black holes (a blank or error page has a handful of
  // colours; a tile not yet arrived is black). Taken once every tile
  // in view after the pan has arrived and faded in, not while some are black.
  EXPECT_TRUE(
      b.wait_for("const t = [...document.querySelectorAll('.leaflet-tile')]; return "
                 "t.length > 0 && t.every(e => e.classList.contains('leaflet-tile-loaded') "
                 "&& getComputedStyle(e).opacity === '1');",
                 180))
      << "tiles still loading after three minutes (a sanitizer build renders them ~10x slower)";
  std::string png = base64_decode(b.session("GET", "/screenshot").get<std::string>());
  std::string path =
      ::testing::TempDir() + "/boxwood_viewer_shot_" + std::to_string(::getpid()) + ".png";
  std::ofstream(path, std::ios::binary) << png;
  Image shot = read_image(path);
  ASSERT_GT(shot.width, 400);
  std::set<int> colours;
  double lo = 1e9, hi = -1e9;
  size_t samples = 0, black = 0;
  for (int y = 0; y < shot.height; y += 3)
    for (int x = 0; x < shot.width * 6 / 10; x += 3) {
      Color c = shot.get(x, y);
      colours.insert(static_cast<int>(c.x * 63) << 12 | static_cast<int>(c.y * 63) << 6 |
                     static_cast<int>(c.z * 63));
      double l = c.x + c.y + c.z;
      lo = std::min(lo, l);
      hi = std::max(hi, l);
      samples++;
      black += l < 0.05;
    }
  // A flat-shaded city at zoom 5 has some 30-40 colours at this quantisation.
  EXPECT_GT(colours.size(), 20u) << "the screenshot (" << path << ") looks blank";
  EXPECT_GT(hi - lo, 0.5) << path;
  EXPECT_LT(black, samples / 10) << "tiles missing from the screenshot (" << path << ")";
}

}  // namespace
}  // namespace boxwood
