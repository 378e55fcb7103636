#include "service/http_util.h"

#include "frontend/parse_values.h"

namespace boxwood {

using nlohmann::json;

namespace {
thread_local const char* t_route = nullptr;
}

const char* current_route() {
  return t_route ? t_route : "unrouted";
}
void set_current_route(const char* name) {
  t_route = name;
}

std::string json_text(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(json_text(body) + "\n", "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& message) {
  send_json(res, status, {{"error", message}});
}

const char* reason_phrase(int status) {
  switch (status) {
    case 400:
      return "Bad Request";
    case 401:
      return "Unauthorized";
    case 403:
      return "Forbidden";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 409:
      return "Conflict";
    case 411:
      return "Length Required";
    case 413:
      return "Payload Too Large";
    case 414:
      return "URI Too Long";
    case 415:
      return "Unsupported Media Type";
    case 416:
      return "Range Not Satisfiable";
    case 500:
      return "Internal Server Error";
    case 503:
      return "Service Unavailable";
    default:
      return "Error";
  }
}

httplib::Server::Handler route(const char* name, RouteFn fn) {
  return [name, fn = std::move(fn)](const httplib::Request& req, httplib::Response& res) {
    set_current_route(name);
    try {
      fn(req, res);
    } catch (const HttpError& e) {
      send_error(res, e.status, e.what());
      if (e.retry_after_s > 0) res.set_header("Retry-After", std::to_string(e.retry_after_s));
    } catch (const std::invalid_argument& e) {
      send_error(res, 400, e.what());
    } catch (const std::exception& e) {
      send_error(res, 500, std::string("internal error: ") + e.what());
    }
  };
}

Query::Query(const httplib::Request& req, std::initializer_list<const char*> allowed) : req_(req) {
  for (const auto& [key, value] : req.params) {
    bool known = false;
    for (const char* a : allowed) known = known || key == a;
    if (!known) throw HttpError(400, "unknown query parameter '" + key + "'");
    if (req.get_param_value_count(key) > 1)
      throw HttpError(400, "query parameter '" + key + "' is given more than once");
  }
}

std::optional<std::string> Query::text(const char* name) const {
  if (!req_.has_param(name)) return std::nullopt;
  return req_.get_param_value(name);
}

std::optional<int> Query::integer(const char* name, int lo, int hi) const {
  auto t = text(name);
  if (!t) return std::nullopt;
  int64_t v = t->size() > 1 && (*t)[0] == '-' ? -1 : parse_index(*t, name);
  if (v < lo || v > hi)
    throw HttpError(400, std::string(name) + " must be an integer from " + std::to_string(lo) +
                             " to " + std::to_string(hi));
  return static_cast<int>(v);
}

std::optional<double> Query::number(const char* name) const {
  auto t = text(name);
  if (!t) return std::nullopt;
  return parse_number(name, *t);
}

std::optional<Vec3> Query::vec3(const char* name) const {
  auto t = text(name);
  if (!t) return std::nullopt;
  return parse_vec3(name, *t);
}

int64_t parse_index(const std::string& text, const char* what) {
  if (text.empty() || text.size() > 18)
    throw HttpError(400, std::string(what) + " must be a non-negative integer");
  int64_t v = 0;
  for (char c : text) {
    if (c < '0' || c > '9')
      throw HttpError(400, std::string(what) + " must be a non-negative integer");
    v = v * 10 + (c - '0');
  }
  return v;
}

bool bearer_matches(const httplib::Request& req, const std::string& token) {
  if (token.empty() || req.get_header_value_count("Authorization") != 1) return false;
  const std::string& h = req.get_header_value("Authorization");
  const std::string want = "Bearer " + token;
  // Constant time in the token: every byte is compared whatever differs first.
  unsigned diff = h.size() == want.size() ? 0u : 1u;
  for (size_t i = 0; i < want.size(); ++i)
    diff |=
        static_cast<unsigned char>(want[i]) ^ static_cast<unsigned char>(i < h.size() ? h[i] : 0);
  return diff == 0;
}

}  // namespace boxwood
