#include "service/scene_registry.h"

#include <sys/stat.h>

#include <cctype>
#include <cstdio>
#include <stdexcept>

#include "base/paths.h"
#include "service/etag.h"

namespace boxwood {

namespace {

// The snapshot of `source` as its file is now. A store's file is the same
// before and after it is opened, so the stamp (and the fingerprint made of
// it) is that of the file the snapshot reads.
std::shared_ptr<ServedScene> open_scene(const std::string& source, const WorkingSetOptions& cache) {
  auto served = std::make_shared<ServedScene>();
  served->source = source;
  served->is_store =
      source.rfind("builtin:", 0) != 0 && (is_sqlite_file(source) || source.ends_with(".db"));
  served->cache = cache;
  Fingerprint f;
  f.add(std::string_view("boxwood-serve-1")).add(source).add_file("/proc/self/exe");
  if (!served->is_store) {
    served->scene = std::make_shared<const Scene>(open_source(source, cache));
    served->fingerprint = f.add_file(source).value();
    return served;
  }
  for (int attempt = 0;; ++attempt) {
    served->file = stamp_of(source);
    served->scene = std::make_shared<const Scene>(open_source(source, cache));
    if (stamp_of(source) == served->file) break;
    if (attempt == 3) throw std::runtime_error(source + ": replaced again and again while opened");
  }
  // Not the device or inode: replicas on other machines see other numbers.
  f.add(served->file.size).add(static_cast<uint64_t>(served->file.mtime_ns));
  served->fingerprint = f.value();
  return served;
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

FileStamp stamp_of(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return {};
  return {static_cast<uint64_t>(st.st_dev), static_cast<uint64_t>(st.st_ino),
          static_cast<uint64_t>(st.st_size),
          static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec};
}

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
  auto served = open_scene(source, cache);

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

std::shared_ptr<const ServedScene> SceneRegistry::current(const std::string& name) const {
  std::lock_guard lock(mutex_);
  auto it = scenes_.find(name);
  return it == scenes_.end() ? nullptr : it->second;
}

std::shared_ptr<const ServedScene> SceneRegistry::find(const std::string& name) {
  return fresh(current(name));
}

std::vector<std::shared_ptr<const ServedScene>> SceneRegistry::all() {
  std::vector<std::shared_ptr<const ServedScene>> out;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [name, s] : scenes_) out.push_back(s);
  }
  for (auto& s : out) s = fresh(s);
  return out;
}

std::shared_ptr<const ServedScene> SceneRegistry::fresh(std::shared_ptr<const ServedScene> s) {
  if (!s || !s->is_store || stamp_of(s->source) == s->file) return s;
  std::lock_guard lock(reopen_mutex_);
  s = current(s->name);  // perhaps opened again while this one waited
  FileStamp now = stamp_of(s->source);
  if (now == s->file) return s;
  auto failed = failed_.find(s->name);
  if (failed != failed_.end() && failed->second == now) return s;
  try {
    return open_again(*s);
  } catch (const std::exception& e) {
    // Keep serving what was open (its file is still readable) until the file
    // changes again.
    failed_[s->name] = now;
    std::fprintf(
        stderr,
        "boxwood serve: scene '%s': cannot open %s again (%s); still serving generation %llu\n",
        s->name.c_str(), s->source.c_str(), e.what(),
        static_cast<unsigned long long>(s->scene->generation));
    return s;
  }
}

std::shared_ptr<const ServedScene> SceneRegistry::reopen(const std::string& name) {
  auto s = current(name);
  if (!s) throw std::invalid_argument("no scene '" + name + "'");
  std::lock_guard lock(reopen_mutex_);
  return open_again(*current(name));
}

// Under reopen_mutex_.
std::shared_ptr<const ServedScene> SceneRegistry::open_again(const ServedScene& old) {
  auto next = open_scene(old.source, old.cache);
  next->name = old.name;
  failed_.erase(old.name);
  std::lock_guard lock(mutex_);
  scenes_[old.name] = next;
  return next;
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
