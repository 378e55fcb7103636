#include "service/routes_images.h"

#include <atomic>
#include <chrono>
#include <cstdio>

#include "core/camera.h"
#include "imageio/image_io.h"
#include "service/etag.h"
#include "service/http_util.h"
#include "service/tile_math.h"

namespace boxwood {

namespace {

const char* content_type(const std::string& ext) {
  if (ext == "png") return "image/png";
  if (ext == "jpg") return "image/jpeg";
  return "image/x-exr";
}

// One image to answer: everything its bytes depend on.
struct ImageJob {
  std::shared_ptr<const ServedScene> served;
  View view;
  ImageRequest request;
  std::string ext;
  const char* kind;  // "tile" or "render"
};

std::string etag_of(const ImageJob& j) {
  Fingerprint f;
  f.add(j.served->fingerprint).add(j.served->scene->generation).add(std::string_view(j.kind));
  const View& v = j.view;
  f.add(v.name).add(v.eye.x).add(v.eye.y).add(v.eye.z).add(v.look.x).add(v.look.y).add(v.look.z);
  f.add(v.up.x).add(v.up.y).add(v.up.z).add(v.fov);
  const ImageRequest& r = j.request;
  f.add(static_cast<uint64_t>(r.width)).add(static_cast<uint64_t>(r.height));
  f.add(static_cast<uint64_t>(r.window.full_w)).add(static_cast<uint64_t>(r.window.full_h));
  f.add(static_cast<uint64_t>(r.window.x0)).add(static_cast<uint64_t>(r.window.y0));
  f.add(static_cast<uint64_t>(r.spp)).add(r.lod_px).add(r.tol_px).add(j.ext);
  return make_etag(f.value(), j.served->scene->generation);
}

// The deadline of a request arriving now: it covers the wait and the render.
Clock::time_point deadline_after(double seconds) {
  return Clock::now() +
         std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

// The scene's snapshot, held until the answer is made.
std::shared_ptr<const ServedScene> read_scene(ServiceState& st, const std::string& name) {
  auto s = st.scenes.find(name);
  if (!s) throw HttpError(404, "no scene '" + name + "'");
  return s;
}

Bytes render_bytes(ServiceState& st, const ImageJob& j, Clock::time_point deadline) {
  RenderGate::Admission why;
  auto slot = st.gate.enter(deadline, &why);
  if (why == RenderGate::Admission::QueueFull)
    throw HttpError(503, "too many renders in progress; try again shortly", 1);
  if (!slot) throw HttpError(503, "render deadline passed while waiting for a render slot", 2);
  auto start = Clock::now();
  RenderSettings s = render_settings(j.request);
  std::atomic<bool> late{false};
  s.cancelled = [&] { return late = late || Clock::now() > deadline; };
  RenderResult r;
  try {
    r = render(*j.served->scene, j.view, s);
  } catch (const std::runtime_error&) {
    if (late) throw HttpError(503, "render deadline exceeded", 2);
    throw;
  }
  auto bytes = std::make_shared<const std::string>(encode_image(r.image, j.ext));
  st.metrics.observe_render(std::chrono::duration<double>(Clock::now() - start).count());
  st.scenes.add_render(j.served->name, r);
  return bytes;
}

// A window that meets nothing renders to the background alone: its bytes are
// shared by every such tile of every scene with that background and spp, and
// cost neither a render nor an encoding after the first.
Bytes empty_bytes(ServiceState& st, const ImageJob& j) {
  Fingerprint f;
  const Color& bg = j.served->scene->background;
  f.add(bg.x).add(bg.y).add(bg.z).add(static_cast<uint64_t>(j.request.spp)).add(j.ext);
  f.add(static_cast<uint64_t>(j.request.width)).add(static_cast<uint64_t>(j.request.height));
  return st.empty_tiles.get_or_compute(make_etag(f.value(), 0), [&] {
    return std::make_shared<const std::string>(
        encode_image(background_image(*j.served->scene, j.request), j.ext));
  });
}

void answer(ServiceState& st, const httplib::Request& req, httplib::Response& res,
            const ImageJob& j, Clock::time_point deadline) {
  Camera::from_view(j.view, 1, 1);  // a degenerate view is the request's fault: 400
  std::string etag = etag_of(j);
  res.set_header("ETag", etag);
  res.set_header("Cache-Control", "no-cache");  // revalidate: an edit may change any tile
  // The same for nginx in front of replicas (docker/nginx.conf.in), which
  // takes no-cache for "do not store": store it, stale at once, so that every
  // use is revalidated by this ETag.
  res.set_header("X-Accel-Expires", "@1");
  if (req.has_header("If-None-Match") &&
      etag_matches(req.get_header_value("If-None-Match"), etag)) {
    res.status = 304;
    return;
  }
  Bytes bytes;
  if (std::string_view(j.kind) == "tile" &&
      window_misses_scene(*j.served->scene, j.view, j.request)) {
    bytes = empty_bytes(st, j);
    res.set_header("X-Boxwood-Tile", "empty");
  } else {
    // How long the render took, for the viewer's chart (the Resource Timing
    // API shows a same-origin Server-Timing header to the page).
    auto start = Clock::now();
    bool rendered = false;
    bytes = st.tiles.get_or_compute(etag, [&] {
      rendered = true;
      return render_bytes(st, j, deadline);
    });
    double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    char timing[64];
    std::snprintf(timing, sizeof timing, "%s;dur=%.3f", rendered ? "render" : "tile-cache", ms);
    res.set_header("Server-Timing", timing);
  }
  res.status = 200;
  res.set_content(*bytes, content_type(j.ext));
}

void tile(ServiceState& st, const httplib::Request& req, httplib::Response& res) {
  auto deadline = deadline_after(st.options.limits.render_deadline_s);
  Query q(req, {});
  ImageJob j;
  j.served = read_scene(st, req.matches[1]);
  const std::string view_name = req.matches[2];
  const View* view = find_view(*j.served->scene, view_name);
  if (!view) throw HttpError(404, no_such_view(*j.served->scene, view_name));
  j.view = *view;
  int64_t z = parse_index(req.matches[3], "z");
  int64_t x = parse_index(req.matches[4], "x");
  int64_t y = parse_index(req.matches[5], "y");
  if (z > st.options.limits.max_zoom)
    throw HttpError(404, "z must be at most " + std::to_string(st.options.limits.max_zoom));
  int64_t n = tiles_per_side(static_cast<int>(z));
  if (x >= n || y >= n)
    throw HttpError(404, "x and y must be below 2^z at zoom " + std::to_string(z));
  j.request =
      tile_request({static_cast<int>(z), x, y}, st.options.tile_spp, st.options.tile_lod_px);
  j.ext = req.matches[6];
  j.kind = "tile";
  answer(st, req, res, j, deadline);
}

void any_view(ServiceState& st, const httplib::Request& req, httplib::Response& res) {
  auto deadline = deadline_after(st.options.limits.render_deadline_s);
  const ServeLimits& lim = st.options.limits;
  Query q(req, {"view", "eye", "look", "up", "fov", "w", "h", "spp", "lod"});
  ImageJob j;
  j.served = read_scene(st, req.matches[1]);
  ViewChoice c;
  c.name = q.text("view").value_or("");
  c.eye = q.vec3("eye");
  c.look = q.vec3("look");
  c.up = q.vec3("up");
  c.fov = q.number("fov");
  if (!c.name.empty() && !find_view(*j.served->scene, c.name))
    throw HttpError(404, no_such_view(*j.served->scene, c.name));
  j.view = resolve_view(*j.served->scene, c);
  ImageRequest& r = j.request;
  r.width = q.integer("w", 1, lim.max_image_side).value_or(640);
  r.height = q.integer("h", 1, lim.max_image_side).value_or(480);
  if (static_cast<long long>(r.width) * r.height > lim.max_image_pixels)
    throw HttpError(400, "w·h must be at most " + std::to_string(lim.max_image_pixels) + " pixels");
  r.spp = q.integer("spp", 1, lim.max_spp).value_or(1);
  r.lod_px = q.number("lod").value_or(0);
  if (!(r.lod_px >= 0 && r.lod_px <= 1e6)) throw HttpError(400, "lod must be from 0 to 1e6 pixels");
  j.ext = req.matches[2];
  j.kind = "render";
  answer(st, req, res, j, deadline);
}

}  // namespace

void install_image_routes(httplib::Server& server, ServiceState& st) {
  server.Get(R"(/api/scenes/([^/]+)/views/([^/]+)/tiles/([^/]+)/([^/]+)/([^/]+)\.(png|jpg|exr))",
             route("tile", [&st](const auto& req, auto& res) { tile(st, req, res); }));
  server.Get(R"(/api/scenes/([^/]+)/render\.(png|jpg|exr))",
             route("render", [&st](const auto& req, auto& res) { any_view(st, req, res); }));
}

}  // namespace boxwood
