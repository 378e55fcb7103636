// What one `boxwood serve` accepts and spends: every bound on a request, in
// one place, so the checks and the --help text agree.
#pragma once
#include <cstddef>
#include <cstdint>

namespace boxwood {

struct ServeLimits {
  // Requests. The request line and each header line are bounded by
  // cpp-httplib's compiled-in 8192 bytes.
  size_t max_body_bytes = 64 * 1024;  // editor bodies are small JSON objects

  // Images.
  int max_image_side = 4096;             // w, h of render.{png,jpg,exr}
  long long max_image_pixels = 4 << 20;  // w·h
  int max_spp = 64;
  int max_zoom = 30;  // 256·2^30 px: offsets and sample hashes stay exact in double

  // Work. Renders beyond max_renders wait in a queue of max_queued; the rest
  // are told 503 with Retry-After at once.
  int max_renders = 2;
  // A browser cancels the tiles it no longer needs when the user zooms, but a
  // cancelled request's render still runs to the end (cpp-httplib 0.11 cannot
  // tell that the client left), so one viewer can have more than its six
  // connections' worth of renders queued.
  int max_queued = 24;
  double render_deadline_s = 30;  // from arrival; covers the wait and the render

  // Connections: worker threads, and accepted connections waiting for one.
  // When that queue is full the accept loop waits (the kernel's backlog holds
  // the rest), so nothing grows without bound.
  // More than max_renders + max_queued, so that the render queue, not the
  // connection queue, is what refuses work.
  int http_threads = 64;
  int max_pending_connections = 128;
  int io_timeout_s = 5;  // read and write
  int keep_alive_s = 2;
  int keep_alive_max = 100;
  // Slow clients (service/connection_guard.h): each request head must arrive
  // within head_deadline_s of the connection's accept or of its previous
  // answer, and one client address holds at most max_client_connections.
  double head_deadline_s = 10;
  int max_client_connections = 32;
  size_t max_head_bytes = 64 * 1024;  // a request head's lines together

  // Caches.
  uint64_t tile_cache_bytes = uint64_t{64} << 20;
};

}  // namespace boxwood
