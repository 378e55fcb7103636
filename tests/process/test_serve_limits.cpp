// The service's bounds: concurrent renders and their queue (the rest get 503
// with Retry-After at once), the per-request deadline, and that the server is
// unharmed afterwards.
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/serve_process.h"

namespace boxwood {
namespace {

using nlohmann::json;
using test::ServeProcess;

TEST(ServeLimits, RendersBeyondSlotsAndQueueGet503WithRetryAfter) {
  ServeProcess s(
      {"builtin:city", "--max-renders", "1", "--max-queue", "1", "--tile-cache-mb", "0"});
  const int n = 6;
  std::vector<int> status(n);
  std::vector<std::string> retry(n), body(n);
  std::vector<std::thread> threads;
  for (int i = 0; i < n; ++i)
    threads.emplace_back([&, i] {
      auto http = s.client();
      // A different fov each: no two requests share a render.
      std::string path = "/api/scenes/city/render.png?w=512&h=512&fov=" + std::to_string(40 + i);
      auto r = http->Get(path.c_str());
      status[i] = r ? r->status : -1;
      if (r) {
        retry[i] = r->get_header_value("Retry-After");
        body[i] = r->body;
      }
    });
  for (auto& t : threads) t.join();
  int ok = 0, busy = 0;
  for (int i = 0; i < n; ++i) {
    if (status[i] == 200) ok++;
    if (status[i] == 503) {
      busy++;
      EXPECT_EQ(retry[i], "1");
      EXPECT_TRUE(json::parse(body[i])["error"].is_string());
    }
    EXPECT_TRUE(status[i] == 200 || status[i] == 503) << status[i];
  }
  EXPECT_GE(ok, 2);    // the one running and the one queued
  EXPECT_GE(busy, 2);  // the rest, refused at once
  auto http = s.client();
  auto m = http->Get("/metrics");
  ASSERT_TRUE(m);
  EXPECT_NE(
      m->body.find("boxwood_renders_refused_total{reason=\"queue_full\"} " + std::to_string(busy)),
      std::string::npos)
      << m->body;
  EXPECT_NE(m->body.find("boxwood_renders_in_flight 0\n"), std::string::npos);
  auto h = http->Get("/healthz");
  ASSERT_TRUE(h);
  EXPECT_EQ(h->status, 200);
  EXPECT_EQ(s.stop(), 0);
}

TEST(ServeLimits, RenderPastItsDeadlineIsAbandoned) {
  ServeProcess s({"builtin:city", "--deadline", "0.3"});
  auto http = s.client();
  auto start = std::chrono::steady_clock::now();
  // Tens of seconds of work if it ran to the end.
  auto r = http->Get("/api/scenes/city/render.png?w=4096&h=1024&spp=16");
  double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503) << r->body;
  EXPECT_NE(r->body.find("deadline"), std::string::npos) << r->body;
  EXPECT_FALSE(r->get_header_value("Retry-After").empty());
  EXPECT_LT(took, 5.0);
  // The abandoned render is not cached, and small renders still finish in time.
  auto small = http->Get("/api/scenes/city/render.png?w=32&h=32");
  ASSERT_TRUE(small);
  EXPECT_EQ(small->status, 200);
  EXPECT_EQ(s.stop(), 0);
}

}  // namespace
}  // namespace boxwood
