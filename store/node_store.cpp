#include "store/node_store.h"

#include <sys/stat.h>

#include <cstring>
#include <fstream>
#include <map>

#include "core/patch_expander.h"
#include "core/tree_expander.h"
#include "store/format.h"
#include "store/record.h"
#include "store/sqlite_db.h"
#include "store/store_error.h"

namespace boxwood {

namespace {

uint32_t be32(const unsigned char* p) {
  return uint32_t{p[0]} << 24 | uint32_t{p[1]} << 16 | uint32_t{p[2]} << 8 | uint32_t{p[3]};
}

// What can be told from the file's first 100 bytes, before SQLite sees it:
// there, SQLite, complete, and a Boxwood store. Returns the file's size.
uint64_t check_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw StoreError(path + ": cannot open the store (no such file, or not readable)");
  auto size = static_cast<uint64_t>(in.tellg());
  unsigned char h[100] = {};
  in.seekg(0);
  in.read(reinterpret_cast<char*>(h), sizeof h);
  if (size < sizeof h || std::memcmp(h, "SQLite format 3", 16) != 0)
    throw StoreError(path + ": not a Boxwood store (not an SQLite file)");
  uint32_t page = uint32_t{h[16]} << 8 | h[17];
  if (page == 1) page = 65536;
  if (page < 512 || (page & (page - 1)) != 0)
    throw StoreError(path + ": damaged (the SQLite header's page size is " + std::to_string(page) +
                     ")");
  // The header's page count is valid when its "version-valid-for" matches
  // the change counter (SQLite's file format, section 1.3.7).
  uint32_t pages = be32(h + 28);
  bool counted = pages != 0 && be32(h + 92) == be32(h + 24);
  uint64_t expected = uint64_t{pages} * page;
  if ((counted && size < expected) || size % page != 0)
    throw StoreError(path + ": truncated (the file has " + std::to_string(size) +
                     " bytes; its header says " + std::to_string(expected) + ")");
  if (be32(h + 68) != kStoreApplicationId)
    throw StoreError(path + ": not a Boxwood store (an SQLite database of another kind)");
  return size;
}

// The file `path` names now, or false when it names none.
bool file_id(const std::string& path, uint64_t* device, uint64_t* inode) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  *device = static_cast<uint64_t>(st.st_dev);
  *inode = static_cast<uint64_t>(st.st_ino);
  return true;
}

}  // namespace

// One read-only connection and its prepared cluster query; used by one thread
// at a time (the pool hands it out).
class NodeStore::Connection {
 public:
  Connection(const std::string& path, const NodeStoreOptions& o, uint64_t file_bytes)
      : db_(path, OpenMode::Immutable) {
    db_.exec("PRAGMA cache_size=-" + std::to_string(o.page_cache_kib));
    if (o.mmap) db_.exec("PRAGMA mmap_size=" + std::to_string(file_bytes));
    // Reads the schema: the file is open from here on, whatever its path
    // names later.
    Statement(db_, "SELECT 1 FROM meta LIMIT 1").step();
  }

  Database& db() { return db_; }

  // The cluster's blob and node count; false when there is no such cluster.
  bool read(uint64_t cluster, std::string* blob, int64_t* count) {
    if (!select_)
      select_ = std::make_unique<Statement>(db_, "SELECT nodes, data FROM clusters WHERE id = ?");
    Statement& s = *select_;
    s.bind(1, static_cast<int64_t>(cluster));
    bool found = false;
    try {
      found = s.step();
      if (found) {
        *count = s.column_int64(0);
        blob->assign(s.column_blob(1));
      }
    } catch (...) {
      s.reset();
      throw;
    }
    s.reset();
    return found;
  }

 private:
  Database db_;
  std::unique_ptr<Statement> select_;
};

NodeStore::NodeStore(std::string path, NodeStoreOptions options)
    : path_(std::move(path)), options_(options) {
  // The path names the same file before and after the first connection
  // opens it, so that file is the one the connection reads (a path never
  // comes back to a file it has left: the file would need another name).
  std::unique_ptr<Connection> c;
  uint64_t bytes = 0;
  for (int attempt = 0;; ++attempt) {
    uint64_t dev = 0, ino = 0;
    bool found = file_id(path_, &dev, &ino);
    bytes = check_file(path_);
    try {
      c = std::make_unique<Connection>(path_, options_, bytes);
    } catch (const StoreError& e) {
      if (std::strstr(e.what(), "no such table"))
        throw StoreError(path_ + ": not a Boxwood store (it has no meta table)");
      throw;
    }
    if (found && file_id(path_, &device_, &inode_) && device_ == dev && inode_ == ino) break;
    if (attempt == 3) throw StoreError(path_ + ": replaced again and again while being opened");
  }
  std::map<std::string, std::string> rows;
  Statement s(c->db(), "SELECT key, value FROM meta");
  while (s.step()) rows[std::string(s.column_blob(0))] = std::string(s.column_blob(1));
  scene_ = scene_from_meta(rows, path_, &layout_);
  file_bytes_ = bytes;
  pool_.push_back(std::move(c));
}

NodeStore::~NodeStore() = default;

bool NodeStore::still_the_file() const {
  uint64_t dev = 0, ino = 0;
  return file_id(path_, &dev, &ino) && dev == device_ && ino == inode_;
}

std::unique_ptr<NodeStore::Connection> NodeStore::borrow() {
  std::unique_lock lock(pool_mutex_);
  for (;;) {
    if (!pool_.empty()) {
      auto c = std::move(pool_.back());
      pool_.pop_back();
      return c;
    }
    if (!replaced_) {
      // One more thread reading: a new connection, if its file is still ours.
      lock.unlock();
      std::unique_ptr<Connection> c;
      try {
        c = std::make_unique<Connection>(path_, options_, file_bytes_);
      } catch (const StoreError&) {
        if (still_the_file()) throw;  // our file, unreadable: a real error
      }
      if (c && still_the_file()) return c;
      lock.lock();
      replaced_ = true;
      continue;  // one may have come back meanwhile
    }
    // The store was replaced: wait for one of the connections on our file.
    returned_.wait(lock);
  }
}

void NodeStore::give_back(std::unique_ptr<Connection> c) {
  {
    std::lock_guard lock(pool_mutex_);
    pool_.push_back(std::move(c));
  }
  returned_.notify_one();
}

BlockRef NodeStore::locate(NodeId id) const {
  return {cluster_of(id), slot_of(id)};
}

Block NodeStore::load(uint64_t cluster) {
  std::string blob;
  int64_t count = 0;
  std::unique_ptr<Connection> c = borrow();
  bool found;
  try {
    found = c->read(cluster, &blob, &count);
  } catch (...) {
    give_back(std::move(c));
    throw;
  }
  give_back(std::move(c));
  std::string what = path_ + ": cluster " + std::to_string(cluster);
  if (!found) throw StoreError(what + " is missing (a node refers to it: the store is damaged)");
  Block b;
  b.read_bytes = blob.size();
  b.nodes = decode_cluster(cluster, blob, what);
  if (static_cast<int64_t>(b.nodes.size()) != count)
    throw StoreError(what + ": damaged (it holds " + std::to_string(b.nodes.size()) +
                     " nodes, its row says " + std::to_string(count) + ")");
  return b;
}

Scene open_store(const std::string& path, const WorkingSetOptions& cache) {
  // A store's deferred nodes name their expanders; nothing else registers them.
  register_patch_expander();
  register_tree_expander();
  NodeStoreOptions o;
  o.mmap = cache.budget_bytes == 0;
  auto store = std::make_shared<NodeStore>(path, o);
  Scene s = store->scene();
  s.nodes = std::make_shared<WorkingSet>(store, cache);
  return s;
}

}  // namespace boxwood
