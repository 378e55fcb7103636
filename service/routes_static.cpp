#include "service/routes_static.h"

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "service/http_util.h"
#include "service/viewer_assets.h"

namespace boxwood {

namespace {

const char* mime(std::string_view name) {
  if (name.ends_with(".html")) return "text/html; charset=utf-8";
  if (name.ends_with(".js")) return "text/javascript; charset=utf-8";
  if (name.ends_with(".css")) return "text/css; charset=utf-8";
  if (name.ends_with(".png")) return "image/png";
  return "application/octet-stream";
}

void send_static(httplib::Response& res, std::string_view name, std::string_view body) {
  res.set_header("Cache-Control", "public, max-age=300");
  res.set_content(std::string(body), mime(name));
}

// The Leaflet files the viewer uses; the stylesheet refers to the images.
constexpr const char* kLeafletFiles[] = {"leaflet.js",
                                         "leaflet.css",
                                         "images/layers.png",
                                         "images/layers-2x.png",
                                         "images/marker-icon.png",
                                         "images/marker-icon-2x.png",
                                         "images/marker-shadow.png"};

// Chart.js draws the viewer's live chart of the working set.
constexpr const char* kChartFiles[] = {"chart.min.js"};

// A Debian package's files the viewer serves, read once at start; a warning
// names the package when its first file is missing.
template <size_t N>
std::map<std::string, std::string> read_package(const std::string& dir,
                                                const char* const (&names)[N],
                                                const char* package) {
  std::map<std::string, std::string> files;
  for (const char* name : names) {
    std::ifstream in(dir + "/" + name, std::ios::binary);
    if (!in) continue;
    std::ostringstream text;
    text << in.rdbuf();
    files[name] = text.str();
  }
  if (!files.count(names[0]))
    std::fprintf(stderr, "boxwood serve: warning: no %s/%s (install %s): the viewer will lack it\n",
                 dir.c_str(), names[0], package);
  return files;
}

// GET PREFIX/NAME: one of a package's files.
void install_package_route(httplib::Server& server, const char* prefix,
                           std::map<std::string, std::string> files) {
  auto shared = std::make_shared<const std::map<std::string, std::string>>(std::move(files));
  server.Get(std::string("/") + prefix + "/(.+)",
             route(prefix, [shared](const auto& req, auto& res) {
               auto it = shared->find(std::string(req.matches[1]));
               if (it == shared->end()) throw HttpError(404, "no such file");
               send_static(res, it->first, it->second);
             }));
}

}  // namespace

void install_static_routes(httplib::Server& server, ServiceState& st) {
  auto asset = [](std::string_view name) -> const Asset* {
    for (const Asset& a : viewer_assets())
      if (a.name == name) return &a;
    return nullptr;
  };
  server.Get("/", route("viewer", [asset](const auto&, auto& res) {
               send_static(res, "index.html", asset("index.html")->text);
             }));
  server.Get(R"(/viewer/([^/]+))", route("viewer", [asset](const auto& req, auto& res) {
               const Asset* a = asset(std::string(req.matches[1]));
               if (!a || a->name == "index.html") throw HttpError(404, "no such viewer file");
               send_static(res, a->name, a->text);
             }));
  install_package_route(server, "leaflet",
                        read_package(st.options.leaflet_dir, kLeafletFiles, "libjs-leaflet"));
  install_package_route(server, "chartjs",
                        read_package(st.options.chartjs_dir, kChartFiles, "libjs-chart.js"));
}

}  // namespace boxwood
