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

// The Leaflet files the viewer uses; the stylesheet refers to the images.
constexpr const char* kLeafletFiles[] = {"leaflet.js",
                                         "leaflet.css",
                                         "images/layers.png",
                                         "images/layers-2x.png",
                                         "images/marker-icon.png",
                                         "images/marker-icon-2x.png",
                                         "images/marker-shadow.png"};

std::map<std::string, std::string> read_leaflet(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const char* name : kLeafletFiles) {
    std::ifstream in(dir + "/" + name, std::ios::binary);
    if (!in) continue;
    std::ostringstream text;
    text << in.rdbuf();
    files[name] = text.str();
  }
  if (!files.count("leaflet.js"))
    std::fprintf(stderr,
                 "boxwood serve: warning: no %s/leaflet.js (install libjs-leaflet): the "
                 "viewer will not work\n",
                 dir.c_str());
  return files;
}

void send_static(httplib::Response& res, std::string_view name, std::string_view body) {
  res.set_header("Cache-Control", "public, max-age=300");
  res.set_content(std::string(body), mime(name));
}

}  // namespace

void install_static_routes(httplib::Server& server, ServiceState& st) {
  auto leaflet = std::make_shared<const std::map<std::string, std::string>>(
      read_leaflet(st.options.leaflet_dir));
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
  server.Get(R"(/leaflet/(.+))", route("leaflet", [leaflet](const auto& req, auto& res) {
               auto it = leaflet->find(std::string(req.matches[1]));
               if (it == leaflet->end()) throw HttpError(404, "no such Leaflet file");
               send_static(res, it->first, it->second);
             }));
}

}  // namespace boxwood
