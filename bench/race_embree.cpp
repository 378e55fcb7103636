#include "bench/race_embree.h"

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace boxwood::race {

namespace {

std::atomic<int64_t> g_bytes{0};

bool monitor(void*, ssize_t bytes, bool) {
  g_bytes += bytes;
  return true;
}

RTCDevice device() {
  static RTCDevice d = [] {
    RTCDevice dev = rtcNewDevice(nullptr);
    if (!dev) throw std::runtime_error("embree: cannot create a device");
    rtcSetDeviceMemoryMonitorFunction(dev, monitor, nullptr);
    return dev;
  }();
  return d;
}

RTCScene mesh_scene(const Triangles& t) {
  RTCScene s = rtcNewScene(device());
  RTCGeometry g = rtcNewGeometry(device(), RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, t.v.size()));
  for (size_t i = 0; i < t.v.size(); ++i)
    for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(t.v[i][k]);
  auto* idx = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, t.f.size()));
  std::memcpy(idx, t.f.data(), t.f.size() * 12);
  rtcCommitGeometry(g);
  rtcAttachGeometry(s, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(s);
  return s;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

struct EmbreeScene::Impl {
  RTCScene scene = nullptr;
  std::vector<RTCScene> prototypes;
  int64_t bytes_before = 0, bytes_after = 0;
};

EmbreeScene::EmbreeScene() : impl_(std::make_unique<Impl>()) {}

EmbreeScene::~EmbreeScene() {
  for (RTCScene p : impl_->prototypes) rtcReleaseScene(p);
  if (impl_->scene) rtcReleaseScene(impl_->scene);
}

int64_t EmbreeScene::bytes() const {
  return impl_->bytes_after - impl_->bytes_before;
}

std::unique_ptr<EmbreeScene> EmbreeScene::flat(const Triangles& t) {
  std::unique_ptr<EmbreeScene> e(new EmbreeScene);
  device();
  e->impl_->bytes_before = g_bytes;
  auto t0 = std::chrono::steady_clock::now();
  e->impl_->scene = mesh_scene(t);
  e->build_s_ = seconds_since(t0);
  e->impl_->bytes_after = g_bytes;
  return e;
}

std::unique_ptr<EmbreeScene> EmbreeScene::instanced(const Instanced& in) {
  std::unique_ptr<EmbreeScene> e(new EmbreeScene);
  device();
  e->impl_->bytes_before = g_bytes;
  auto t0 = std::chrono::steady_clock::now();
  for (const Triangles& p : in.prototypes) e->impl_->prototypes.push_back(mesh_scene(p));
  RTCScene top = rtcNewScene(device());
  for (const Instanced::Instance& i : in.instances) {
    RTCGeometry g = rtcNewGeometry(device(), RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, e->impl_->prototypes[i.prototype]);
    float m[12];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) m[r * 4 + c] = static_cast<float>(i.local_to_world.m[r][c]);
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, m);
    rtcCommitGeometry(g);
    rtcAttachGeometry(top, g);
    rtcReleaseGeometry(g);
  }
  if (!in.loose.f.empty()) {
    RTCScene loose = mesh_scene(in.loose);
    e->impl_->prototypes.push_back(loose);
    RTCGeometry g = rtcNewGeometry(device(), RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, loose);
    rtcCommitGeometry(g);
    rtcAttachGeometry(top, g);
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(top);
  e->impl_->scene = top;
  e->build_s_ = seconds_since(t0);
  e->impl_->bytes_after = g_bytes;
  return e;
}

double EmbreeScene::render(const Camera& cam, int w, int h, int threads,
                           std::vector<float>* t) const {
  t->assign(static_cast<size_t>(w) * h, std::numeric_limits<float>::infinity());
  const int tiles_x = (w + 31) / 32, tiles = tiles_x * ((h + 31) / 32);
  auto t0 = std::chrono::steady_clock::now();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(0, tiles, [&](int tile) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      int x0 = (tile % tiles_x) * 32, y0 = (tile / tiles_x) * 32;
      for (int y = y0; y < std::min(y0 + 32, h); ++y) {
        for (int x = x0; x < std::min(x0 + 32, w); ++x) {
          Ray r = cam.ray(x + 0.5, y + 0.5);
          RTCRayHit rh;
          rh.ray.org_x = static_cast<float>(r.o.x);
          rh.ray.org_y = static_cast<float>(r.o.y);
          rh.ray.org_z = static_cast<float>(r.o.z);
          rh.ray.dir_x = static_cast<float>(r.d.x);
          rh.ray.dir_y = static_cast<float>(r.d.y);
          rh.ray.dir_z = static_cast<float>(r.d.z);
          rh.ray.tnear = 0;
          rh.ray.tfar = std::numeric_limits<float>::infinity();
          rh.ray.mask = ~0u;
          rh.ray.time = 0;
          rh.ray.flags = 0;
          rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
          rtcIntersect1(impl_->scene, &ctx, &rh);
          if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID)
            (*t)[static_cast<size_t>(y) * w + x] = rh.ray.tfar;
        }
      }
    });
  });
  return seconds_since(t0);
}

}  // namespace boxwood::race
