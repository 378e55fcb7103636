// builtin:vdb through the working set: leaves are expanded only when pierced,
// and the image is the same for any cache budget (even one far under the
// expanded grid, which keeps evicting) and any thread count.
#include <gtest/gtest.h>

#include "core/render.h"
#include "core/vdb_leaf.h"
#include "scenes/src/builtin.h"
#include "store/working_set.h"

namespace boxwood {
namespace {

struct Rendered {
  std::vector<uint8_t> rgb;
  CacheCounters cache;
};

Rendered render_vdb(const Scene& base, uint64_t budget, int threads) {
  Scene s = base;
  s.nodes = std::make_shared<WorkingSet>(base.nodes, WorkingSetOptions{budget, 16, true});
  RenderSettings rs;
  rs.width = 80;
  rs.height = 60;
  rs.threads = threads;
  RenderResult r = render(s, s.views.at(0), rs);
  return {r.image.rgb, s.nodes->cache_counters()};
}

TEST(Vdb, SameImageWhateverTheBudgetOrThreads) {
  for (const char* spec : {"vdb", "vdb?refined=1"}) {
    SCOPED_TRACE(spec);
    Scene base = load_builtin(spec);
    Rendered whole = render_vdb(base, 0, 1);
    EXPECT_GT(whole.cache.expansions, 50u);
    EXPECT_EQ(whole.cache.evictions, 0u);
    Rendered tiny = render_vdb(base, 256 << 10, 2);
    EXPECT_LT(tiny.cache.budget_bytes, whole.cache.peak_bytes / 10);
    EXPECT_GT(tiny.cache.evictions, 0u);
    EXPECT_EQ(tiny.rgb, whole.rgb);
    EXPECT_EQ(render_vdb(base, 2 << 20, 8).rgb, whole.rgb);
  }
}

// Only leaves a ray pierces are expanded: a narrow view sees a few of them.
TEST(Vdb, ExpandsOnlyPiercedLeaves) {
  Scene s = load_builtin("vdb");
  uint64_t leaves = 0;
  for (NodeId id = 0;; ++id) {
    NodePtr n;
    try {
      n = s.nodes->get(id);
    } catch (const std::exception&) {
      break;
    }
    if (n->kind == NodeKind::Deferred && n->expander == kExpanderVdb) ++leaves;
  }
  EXPECT_GT(leaves, 500u);
  Rendered all = render_vdb(s, 0, 1);
  EXPECT_LT(all.cache.expansions, leaves);  // the far side is never expanded
  View narrow = s.views.at(0);
  narrow.fov = 3;
  Scene w = s;
  w.nodes = std::make_shared<WorkingSet>(s.nodes, WorkingSetOptions{0, 16, true});
  RenderSettings rs;
  rs.width = 16;
  rs.height = 12;
  render(w, narrow, rs);
  EXPECT_LT(w.nodes->cache_counters().expansions, leaves / 20);
}

// The refined hit differs from the box hit only by less than a voxel: the
// images are close but not equal.
TEST(Vdb, RefinedAndBoxImagesDiffer) {
  Rendered box = render_vdb(load_builtin("vdb"), 0, 2);
  Rendered refined = render_vdb(load_builtin("vdb?refined=1"), 0, 2);
  EXPECT_NE(box.rgb, refined.rgb);
}

}  // namespace
}  // namespace boxwood
