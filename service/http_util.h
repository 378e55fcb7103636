// What every route shares: JSON bodies and errors, checked query parameters,
// and the wrapper that turns exceptions into {"error": "..."} responses.
#pragma once
#include <httplib.h>

#include <functional>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "core/vec.h"

namespace boxwood {

// An answer other than 200, with the reason for the JSON body. A positive
// retry_after_s adds Retry-After (503).
struct HttpError : std::runtime_error {
  HttpError(int status_, const std::string& message, int retry_after = 0)
      : std::runtime_error(message), status(status_), retry_after_s(retry_after) {}
  int status;
  int retry_after_s;
};

// Compact JSON; bytes that are not UTF-8 (from a request) are replaced, never thrown on.
std::string json_text(const nlohmann::json& j);
void send_json(httplib::Response& res, int status, const nlohmann::json& body);
void send_error(httplib::Response& res, int status, const std::string& message);

// "Not Found" for 404, and so on ("Error" for codes without a phrase here).
const char* reason_phrase(int status);

// A handler that records `route` for the metrics and answers any exception
// with a JSON error: HttpError its own status, std::invalid_argument 400, any
// other 500.
using RouteFn = std::function<void(const httplib::Request&, httplib::Response&)>;
httplib::Server::Handler route(const char* name, RouteFn fn);

// The route of the request this thread is answering ("unrouted" if none);
// read and reset by the logger.
const char* current_route();
void set_current_route(const char* name);

// The query of a request, where only the `allowed` names may appear, each at
// most once; anything else is a 400.
class Query {
 public:
  Query(const httplib::Request& req, std::initializer_list<const char*> allowed);
  bool has(const char* name) const { return req_.has_param(name); }
  std::optional<std::string> text(const char* name) const;
  std::optional<int> integer(const char* name, int lo, int hi) const;
  std::optional<double> number(const char* name) const;
  std::optional<Vec3> vec3(const char* name) const;

 private:
  const httplib::Request& req_;
};

// A non-negative decimal integer of at most 18 digits (no sign, no spaces);
// otherwise a 400 naming `what`.
int64_t parse_index(const std::string& text, const char* what);

// True when the Authorization header is exactly "Bearer <token>" (compared in
// constant time); always false for an empty token.
bool bearer_matches(const httplib::Request& req, const std::string& token);

}  // namespace boxwood
