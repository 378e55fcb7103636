#include "core/expander.h"
#include "base/hash.h"

#include <array>
#include <atomic>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>

namespace boxwood {

namespace {

std::array<std::atomic<const Expander*>, kMaxExpanders> g_expanders{};
std::mutex g_register_mutex;
std::array<std::shared_ptr<const Expander>, kMaxExpanders> g_owners;  // keeps them alive

}  // namespace

void register_expander(uint32_t id, std::shared_ptr<const Expander> e) {
  if (id == 0 || id >= kMaxExpanders) throw std::invalid_argument("bad expander id");
  std::lock_guard lock(g_register_mutex);
  if (g_owners[id]) return;
  g_owners[id] = std::move(e);
  g_expanders[id].store(g_owners[id].get(), std::memory_order_release);
}

const Expander& expander(uint32_t id) {
  const Expander* e =
      id < kMaxExpanders ? g_expanders[id].load(std::memory_order_acquire) : nullptr;
  if (!e) throw std::runtime_error("no expander " + std::to_string(id) + " is registered");
  return *e;
}

NodeId derived_id(const Node& d) {
  // Each 64-bit word through splitmix64's finaliser: one step per word, not per
  // byte (this runs for every child of every expansion), and a 63-bit id whose
  // collisions (which would show one patch's expansion for another) are as rare
  // as a random hash's.
  uint64_t h = kGoldenGamma;
  auto mix = [&h](uint64_t v) { h = mix64(h ^ v) + kGoldenGamma; };
  mix(d.expander);
  mix(d.material);
  for (double p : d.params) {
    uint64_t bits;
    std::memcpy(&bits, &p, sizeof bits);
    mix(bits);
  }
  return h | kDerivedBit;
}

NodePtr expand_uncached(const Node& deferred) {
  return std::make_shared<const Node>(expander(deferred.expander).expand(deferred));
}

}  // namespace boxwood
