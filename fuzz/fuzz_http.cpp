// The HTTP request checks (service/http_service.h, service/http_util.h): a
// request head as cpp-httplib hands it over — method, path, query parameters
// and headers — through the checks made before any body is read, and the
// query parameter checks of the render and tile routes.
#include <sstream>

#include "fuzz/fuzz_support.h"
#include "service/http_service.h"
#include "service/http_util.h"

// Input: lines. The first is "METHOD PATH"; then "?name=value" lines are query
// parameters and "Name: value" lines headers.
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(boxwood::fuzz::text(data, size));
  httplib::Request req;
  std::string line;
  std::getline(in, line);
  size_t sp = line.find(' ');
  req.method = line.substr(0, sp);
  req.path = sp == std::string::npos ? "/" : line.substr(sp + 1);
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '?') {
      size_t eq = line.find('=');
      req.params.emplace(line.substr(1, eq == std::string::npos ? eq : eq - 1),
                         eq == std::string::npos ? "" : line.substr(eq + 1));
    } else if (size_t colon = line.find(':'); colon != std::string::npos) {
      req.headers.emplace(line.substr(0, colon), line.substr(colon + 1));
      if (line.compare(0, 6, "Range:") == 0) req.ranges.push_back({0, 1});
    }
  }
  boxwood::ServeLimits limits;
  httplib::Response res;
  boxwood::fuzz::refused_or_accepted([&] { boxwood::check_request_head(limits, req, res); });
  boxwood::fuzz::refused_or_accepted([&] {
    boxwood::Query q(req, {"view", "eye", "look", "up", "fov", "w", "h", "spp", "lod"});
    q.text("view");
    q.vec3("eye");
    q.vec3("look");
    q.number("fov");
    q.integer("w", 1, 4096);
    q.integer("spp", 1, 64);
  });
  boxwood::set_current_route(nullptr);
  return 0;
}
