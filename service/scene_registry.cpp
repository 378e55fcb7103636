#include "service/scene_registry.h"

#include <sys/stat.h>

#include <cctype>
#include <stdexcept>

#include "base/paths.h"
#include "service/etag.h"

namespace boxwood {

namespace {

// Size and modification time of a file (zeros when it is not one).
void file_identity(const std::string& path, Fingerprint* f) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) st = {};
  f->add(static_cast<uint64_t>(st.st_size))
      .add(static_cast<uint64_t>(st.st_mtim.tv_sec))
      .add(static_cast<uint64_t>(st.st_mtim.tv_nsec));
}

std::string default_name(const std::string& source) {
  std::string base = source;
  if (base.rfind("builtin:", 0) == 0) {
    base = base.substr(8);
    base = base.substr(0, base.find('?'));
  } else {
    base = base_of(base);
    if (size_t dot = base.rfind('.'); dot != std::string::npos && dot > 0) base.resize(dot);
  }
  for (char& c : base)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') c = '-';
  if (base.size() > 60) base.resize(60);
  return base.empty() ? "scene" : base;
}

}  // namespace

bool valid_scene_name(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') return false;
  return true;
}

void SceneRegistry::add(const std::string& arg, const WorkingSetOptions& cache) {
  std::string name, source = arg;
  // NAME=SOURCE, where NAME is a plain word (builtin:city?size=8 is not one).
  if (size_t eq = arg.find('='); eq != std::string::npos) {
    std::string head = arg.substr(0, eq);
    if (head.find_first_of(":/?.") == std::string::npos) {
      if (!valid_scene_name(head))
        throw std::invalid_argument("'" + head + "': a scene name is 1 to 64 of A-Z a-z 0-9 _ -");
      name = head;
      source = arg.substr(eq + 1);
    }
  }
  auto served = std::make_shared<ServedScene>();
  served->source = source;
  served->scene = std::make_shared<const Scene>(open_source(source, cache));
  served->cache = cache;
  served->is_store =
      source.rfind("builtin:", 0) != 0 && (is_sqlite_file(source) || source.ends_with(".db"));
  served->guard = std::make_shared<SceneGuard>();
  Fingerprint f;
  f.add(std::string_view("boxwood-serve-1")).add(source);
  file_identity(source, &f);
  file_identity("/proc/self/exe", &f);
  served->fingerprint = f.value();

  std::lock_guard lock(mutex_);
  if (name.empty()) {
    std::string base = default_name(source);
    name = base;
    for (int k = 2; scenes_.count(name); ++k) name = base + "-" + std::to_string(k);
  } else if (scenes_.count(name)) {
    throw std::invalid_argument("two scenes are named '" + name + "'");
  }
  served->name = name;
  scenes_[name] = std::move(served);
}

std::shared_ptr<const ServedScene> SceneRegistry::find(const std::string& name) const {
  std::lock_guard lock(mutex_);
  auto it = scenes_.find(name);
  return it == scenes_.end() ? nullptr : it->second;
}

std::unique_ptr<ReadLockedScene> SceneRegistry::read(const std::string& name) const {
  auto first = find(name);
  if (!first) return nullptr;
  auto r = std::make_unique<ReadLockedScene>();
  r->guard = first->guard;
  r->lock = std::shared_lock<SceneGuard>(*r->guard);
  r->served = find(name);  // the snapshot no edit can replace while the lock is held
  return r;
}

std::vector<std::shared_ptr<const ServedScene>> SceneRegistry::all() const {
  std::lock_guard lock(mutex_);
  std::vector<std::shared_ptr<const ServedScene>> out;
  for (const auto& [name, s] : scenes_) out.push_back(s);
  return out;
}

void SceneRegistry::publish(const std::string& name, std::shared_ptr<const Scene> scene) {
  std::lock_guard lock(mutex_);
  auto it = scenes_.find(name);
  if (it == scenes_.end()) throw std::invalid_argument("no scene '" + name + "'");
  auto next = std::make_shared<ServedScene>(*it->second);
  next->scene = std::move(scene);
  it->second = std::move(next);
}

void SceneRegistry::add_render(const std::string& name, const RenderResult& r) {
  std::lock_guard lock(mutex_);
  RenderTotals& t = totals_[name];
  t.renders++;
  t.time_s += r.time_s;
  t.counters.add(r.counters);
}

RenderTotals SceneRegistry::totals(const std::string& name) const {
  std::lock_guard lock(mutex_);
  auto it = totals_.find(name);
  return it == totals_.end() ? RenderTotals{} : it->second;
}

}  // namespace boxwood
