#include "store/cluster_plan.h"

#include <deque>

#include "store/format.h"
#include "store/record.h"

namespace boxwood {

namespace {

class Planner {
 public:
  Planner(const MemoryGraph& g, uint64_t target)
      : g_(g), first_(g.first_id()), target_(target), placed_(g.size(), false) {
    sizes_.reserve(g.size());
    for (NodeId id = first_; id < g.end_id(); ++id) sizes_.push_back(encoded_size(g.at(id)));
  }

  std::vector<std::vector<NodeId>> run(NodeId top) {
    if (held(top)) seeds_.push_back(top);
    drain();
    // Nodes no top reaches (the builders make none), parents first.
    for (NodeId id = g_.end_id(); id-- > first_;) {
      if (placed(id)) continue;
      seeds_.push_back(id);
      drain();
    }
    close();
    return std::move(clusters_);
  }

 private:
  bool held(NodeId id) const { return id >= first_ && id < g_.end_id(); }
  bool placed(NodeId id) const { return placed_[id - first_]; }

  void drain() {
    while (!seeds_.empty()) {
      NodeId s = seeds_.front();
      seeds_.pop_front();
      if (!placed(s)) fill_from(s);
    }
  }

  // Adds the treelet below `seed` breadth-first. When the cluster fills, what
  // is left of the treelet seeds the next clusters, ahead of other seeds; when
  // the treelet runs out first, the cluster goes on with the next seed.
  void fill_from(NodeId seed) {
    std::deque<NodeId> queue{seed};
    while (!queue.empty()) {
      NodeId id = queue.front();
      if (placed(id)) {
        queue.pop_front();
        continue;
      }
      uint64_t size = sizes_[id - first_];
      if (!current_.empty() && (bytes_ + size > target_ || current_.size() == kMaxSlots)) {
        seeds_.insert(seeds_.begin(), queue.begin(), queue.end());
        close();
        return;
      }
      queue.pop_front();
      placed_[id - first_] = true;
      current_.push_back(id);
      bytes_ += size;
      const ChildBlocks& children = g_.at(id).children;
      for (size_t i = 0; i < children.size(); ++i)
        if (held(children.id(i)) && !placed(children.id(i))) queue.push_back(children.id(i));
    }
  }

  void close() {
    if (current_.empty()) return;
    clusters_.push_back(std::move(current_));
    current_.clear();
    bytes_ = 0;
  }

  const MemoryGraph& g_;
  NodeId first_;
  uint64_t target_;
  std::vector<bool> placed_;
  std::vector<size_t> sizes_;
  std::deque<NodeId> seeds_;
  std::vector<NodeId> current_;
  uint64_t bytes_ = 0;
  std::vector<std::vector<NodeId>> clusters_;
};

}  // namespace

std::vector<std::vector<NodeId>> plan_clusters(const MemoryGraph& graph, NodeId top,
                                               uint64_t target_bytes) {
  return Planner(graph, target_bytes).run(top);
}

}  // namespace boxwood
