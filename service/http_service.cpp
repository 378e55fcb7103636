#include "service/http_service.h"

#include <regex>

#include "service/http_util.h"
#include "service/routes_api.h"
#include "service/routes_editor.h"
#include "service/routes_images.h"
#include "service/routes_static.h"

namespace boxwood {

namespace {

// Makes the connection close once the response is written. cpp-httplib 0.11
// closes a connection only when writing fails, so the body is handed to a
// provider that writes it all and then reports failure.
void close_after_write(httplib::Response& res) {
  auto body = std::make_shared<const std::string>(std::move(res.body));
  res.body.clear();
  res.set_header("Connection", "close");
  res.content_length_ = body->size();
  res.content_provider_ = [body](size_t offset, size_t length, httplib::DataSink& sink) {
    sink.write(body->data() + offset, length);
    return false;
  };
}

// A JSON error after which the connection is closed: the request's body (if
// any) was not read, so what follows on the socket is not a request.
void refuse_and_close(httplib::Response& res, int status, const std::string& message) {
  send_error(res, status, message);
  close_after_write(res);
}

bool all_digits(const std::string& s) {
  if (s.empty() || s.size() > 18) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  return true;
}

// Known paths and the methods they answer, for 405 (with Allow) instead of 404.
struct Resource {
  std::regex pattern;
  const char* allow;
};

const std::vector<Resource>& resources() {
  static const std::vector<Resource> r = {
      {std::regex(R"(/|/healthz|/metrics|/api/stats|/api/scenes|/viewer/.*|/leaflet/.*)"),
       "GET, HEAD"},
      {std::regex(R"(/api/scenes/[^/]+(/render\.[^/]+|/views/.*)?)"), "GET, HEAD"},
      {std::regex(R"(/api/scenes/[^/]+/nodes(/[^/]+)?(/edges(/[^/]+)?)?)"),
       "GET, HEAD, POST, PATCH, DELETE"},
  };
  return r;
}

// Checks made before cpp-httplib reads a body. Its 0.11.4 reads chunked
// bodies and bodies without Content-Length with no size limit (fixed upstream
// in 0.20.1), inflates Content-Encoding bodies without limit, and answers many
// overlapping Range requests by copying the content per range.
httplib::Server::HandlerResponse check_request(const ServiceState& st, const httplib::Request& req,
                                               httplib::Response& res) {
  using HR = httplib::Server::HandlerResponse;
  set_current_route("rejected");
  bool chunked = req.has_header("Transfer-Encoding");
  const std::string length = req.get_header_value("Content-Length");
  bool body_follows = chunked || (!length.empty() && length != "0");
  // A refused request's body is never read, so its connection must close.
  auto refuse = [&](int status, const std::string& message) {
    if (body_follows) {
      refuse_and_close(res, status, message);
    } else {
      send_error(res, status, message);
    }
    return HR::Handled;
  };
  for (const Resource& r : resources()) {
    if (!std::regex_match(req.path, r.pattern)) continue;
    if (std::string(r.allow).find(req.method) == std::string::npos) {
      res.set_header("Allow", r.allow);
      return refuse(405, req.method + " is not allowed here");
    }
    break;
  }
  bool body_method = req.method == "POST" || req.method == "PATCH" || req.method == "PUT";
  if (chunked) return refuse(411, "chunked request bodies are not accepted: send Content-Length");
  if (req.has_header("Content-Encoding")) return refuse(415, "compressed bodies are not accepted");
  if (req.get_header_value_count("Content-Length") > 1)
    return refuse(400, "more than one Content-Length");
  if (!length.empty()) {
    if (!all_digits(length)) return refuse(400, "Content-Length must be a decimal number");
    if (std::stoull(length) > st.options.limits.max_body_bytes)
      return refuse(413, "request bodies are limited to " +
                             std::to_string(st.options.limits.max_body_bytes) + " bytes");
    if (body_follows && !body_method && req.method != "DELETE")
      return refuse(400, "a " + req.method + " request has no body");
  } else if (body_method) {
    return refuse(411, "a request body needs Content-Length");
  }
  if (!req.ranges.empty()) {
    // Any body would be cut into the requested ranges (one copy per range),
    // so this refusal has none.
    res.status = 416;
    res.set_header("Content-Range", "bytes */0");
    return HR::Handled;
  }
  set_current_route(nullptr);
  return HR::Unhandled;
}

}  // namespace

void name_replica(httplib::Server& server, const std::string& name) {
  // Only fixed headers: nothing from a request is ever copied into one.
  httplib::Headers fixed = {{"X-Content-Type-Options", "nosniff"}};
  if (!name.empty()) fixed.emplace("X-Boxwood-Replica", name);
  server.set_default_headers(fixed);
}

void configure_server(httplib::Server& server, ServiceState& st) {
  const ServeLimits& lim = st.options.limits;
  server.new_task_queue = [&st, lim]() -> httplib::TaskQueue* {
    auto* q = new BoundedTaskQueue(lim.http_threads, lim.max_pending_connections);
    st.connections = q;
    return q;
  };
  server.set_payload_max_length(lim.max_body_bytes);
  server.set_read_timeout(lim.io_timeout_s, 0);
  server.set_write_timeout(lim.io_timeout_s, 0);
  server.set_keep_alive_timeout(lim.keep_alive_s);
  server.set_keep_alive_max_count(static_cast<size_t>(lim.keep_alive_max));
  server.set_tcp_nodelay(true);
  name_replica(server, "");

  server.set_pre_routing_handler([&st](const httplib::Request& req, httplib::Response& res) {
    return check_request(st, req, res);
  });
  // Every error is JSON: those of the routes already are; the library's own
  // (400 for a bad request line, 404, 413, 414) get their reason phrase.
  server.set_error_handler(
      httplib::Server::HandlerWithResponse([](const httplib::Request& req, httplib::Response& res) {
        if (res.body.empty() && !res.content_provider_ && req.ranges.empty())
          send_error(res, res.status, reason_phrase(res.status));
        return httplib::Server::HandlerResponse::Handled;
      }));
  // Without a handler of its own the library would copy e.what() into a header.
  server.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr e) {
        std::string what = "unknown";
        try {
          std::rethrow_exception(e);
        } catch (const std::exception& x) {
          what = x.what();
        } catch (...) {
        }
        send_error(res, 500, "internal error: " + what);
      });
  // Under load (connections waiting for a worker), a finished response closes
  // its connection, so the worker moves on to a waiting one instead of serving
  // one keep-alive client for up to keep_alive_max requests.
  // Requests are counted here, before the response is written, not in the
  // logger (which runs after the write): a client that has its answer must
  // find it counted in the next /metrics it asks for.
  server.set_post_routing_handler([&st](const httplib::Request& req, httplib::Response& res) {
    BoundedTaskQueue* q = st.connections.load();
    if (q && q->pending() > 0 && !res.body.empty() && req.ranges.empty()) close_after_write(res);
    st.metrics.count_request(current_route(), res.status);
    set_current_route(nullptr);
  });

  install_api_routes(server, st);
  install_image_routes(server, st);
  install_static_routes(server, st);
  install_editor_routes(server, st);
}

}  // namespace boxwood
