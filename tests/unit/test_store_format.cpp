// The store's binary encoding (docs/STORE.md): records round-trip bit for bit,
// every flipped bit of a cluster is caught by its checksum, damaged data is
// an error and never a crash, and the cluster plan places every node once.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>

#include "core/terminal.h"
#include "store/cluster_plan.h"
#include "store/format.h"
#include "store/record.h"
#include "store/store_error.h"
#include "tests/support.h"

namespace boxwood {
namespace {

Summary random_summary(test::Rng& r) {
  return {r.unit_vector(), r.in_box({0, 0, 0}, {1, 1, 1}), r.uniform(0, 1)};
}

// A node of each kind with random contents; edges to ids below `max_child`.
Node random_node(test::Rng& r, NodeKind kind, NodeId max_child) {
  Node n;
  n.kind = kind;
  n.half = r.in_box({0, 0, 0}, {10, 10, 10});
  if (r.chance(0.3)) n.half.z = 0;
  n.summary = random_summary(r);
  if (kind == NodeKind::Interior) {
    int m = r.integer(1, 12);
    for (int i = 0; i < m; ++i) {
      Edge e;
      e.to_child = r.chance(0.5) ? Affine::translate(r.in_box({-9, -9, -9}, {9, 9, 9}))
                                 : r.placement(0.1, 3, 100);
      e.child = static_cast<NodeId>(r.integer(0, static_cast<int>(max_child)));
      e.child_half = r.in_box({0, 0, 0}, {5, 5, 5});
      e.child_summary = random_summary(r);
      if (r.chance(0.1)) e.to_child = Affine::identity();
      n.children.push_back(e);
    }
  } else if (kind == NodeKind::Terminal && r.chance(0.3)) {  // a face array
    n.terminal = TerminalKind::FaceArray;
    int m = r.integer(1, 11);
    for (int i = 0; i < m; ++i) {
      Face f;
      f.to_face = r.placement(0.1, 3, 10);
      f.hu = r.uniform(0, 2);
      f.hv = r.uniform(0, 2);
      int b = r.integer(0, 5);
      for (int j = 0; j < b; ++j)
        f.bounds.push_back({r.uniform(0.1, 1), r.uniform(-1, 1), r.uniform(-1, 1)});
      f.material = static_cast<uint32_t>(r.integer(0, 1000));
      if (r.chance(0.3)) f.normal = r.unit_vector();
      if (r.chance(0.3)) {
        f.has_plane = true;
        for (double& q : f.plane) q = r.uniform(-2, 2);
      }
      n.faces.push_back(f);
    }
  } else if (kind == NodeKind::Terminal) {
    n.normal = r.unit_vector();
    n.material = static_cast<uint32_t>(r.integer(0, 100000));
    int b = r.integer(0, 5);
    for (int i = 0; i < b; ++i)
      n.bounds.push_back({r.uniform(-1, 1), r.uniform(-1, 1), r.uniform(-1, 1)});
    if (r.chance(0.5)) {  // a normal plane, on a flat face
      n.terminal = TerminalKind::NormalPlane;
      n.half.z = 0;
      for (size_t i = 0; i < kNormalPlaneParams; ++i) n.params.push_back(r.uniform(-2, 2));
    }
  } else {
    n.expander = static_cast<uint32_t>(r.integer(1, 15));
    n.material = static_cast<uint32_t>(r.integer(0, 100));
    int p = r.integer(0, 48);
    for (int i = 0; i < p; ++i) n.params.push_back(r.uniform(-1e6, 1e6));
  }
  return n;
}

using test::same_bits;
bool same_bits(const Summary& a, const Summary& b) {
  return same_bits(a.normal, b.normal) && same_bits(a.albedo, b.albedo) &&
         same_bits(a.coverage, b.coverage);
}

void expect_same(const Node& a, const Node& b) {
  ASSERT_EQ(a.kind, b.kind);
  EXPECT_TRUE(same_bits(a.half, b.half));
  EXPECT_TRUE(same_bits(a.summary, b.summary));
  ASSERT_EQ(a.children.size(), b.children.size());
  for (size_t i = 0; i < a.children.size(); ++i) {
    const Edge x = a.children[i], y = b.children[i];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) EXPECT_TRUE(same_bits(x.to_child.m[r][c], y.to_child.m[r][c]));
    EXPECT_EQ(x.child, y.child);
    EXPECT_TRUE(same_bits(x.child_half, y.child_half));
    EXPECT_TRUE(same_bits(x.child_summary, y.child_summary));
  }
  if (a.kind == NodeKind::Terminal) {
    EXPECT_EQ(a.terminal, b.terminal);
    EXPECT_TRUE(same_bits(a.normal, b.normal));
  }
  if (a.kind != NodeKind::Interior) {
    EXPECT_EQ(a.material, b.material);
  }
  ASSERT_EQ(a.faces.size(), b.faces.size());
  for (size_t i = 0; i < a.faces.size(); ++i) {
    Face x = a.faces[i], y = b.faces[i];
    EXPECT_EQ(std::memcmp(&x.to_face, &y.to_face, sizeof(Affine)), 0);
    EXPECT_TRUE(same_bits(x.hu, y.hu) && same_bits(x.hv, y.hv));
    ASSERT_EQ(x.bounds.size(), y.bounds.size());
    for (size_t j = 0; j < x.bounds.size(); ++j)
      EXPECT_TRUE(same_bits(x.bounds[j].a, y.bounds[j].a) &&
                  same_bits(x.bounds[j].b, y.bounds[j].b) &&
                  same_bits(x.bounds[j].c, y.bounds[j].c));
    EXPECT_EQ(x.material, y.material);
    EXPECT_TRUE(same_bits(x.normal, y.normal));
    EXPECT_EQ(x.has_plane, y.has_plane);
    EXPECT_EQ(std::memcmp(x.plane.data(), y.plane.data(), sizeof x.plane), 0);
  }
  ASSERT_EQ(a.bounds.size(), b.bounds.size());
  for (size_t i = 0; i < a.bounds.size(); ++i)
    EXPECT_TRUE(same_bits(a.bounds[i].c, b.bounds[i].c) && same_bits(a.bounds[i].a, b.bounds[i].a));
  EXPECT_EQ(a.expander, b.expander);
  ASSERT_EQ(a.params.size(), b.params.size());
  for (size_t i = 0; i < a.params.size(); ++i) EXPECT_TRUE(same_bits(a.params[i], b.params[i]));
}

std::vector<Node> random_nodes(uint64_t seed, int n) {
  test::Rng r(seed);
  std::vector<Node> nodes;
  for (int i = 0; i < n; ++i)
    nodes.push_back(random_node(r, static_cast<NodeKind>(i % 3), NodeId{1} << 40));
  return nodes;
}

std::string cluster_of_nodes(uint64_t id, const std::vector<Node>& nodes) {
  std::vector<const Node*> ptrs;
  for (const Node& n : nodes) ptrs.push_back(&n);
  return encode_cluster(id, ptrs);
}

TEST(StoreFormat, RecordsRoundTripBitForBit) {
  std::vector<Node> nodes = random_nodes(7, 300);
  for (const Node& n : nodes) {
    ByteWriter w;
    encode_node(n, w);
    EXPECT_EQ(w.str().size(), encoded_size(n));
    ByteReader r(w.str(), "test");
    Node back = decode_node(r);
    EXPECT_EQ(r.remaining(), 0u);
    expect_same(n, back);
  }
}

TEST(StoreFormat, TranslationAndIdentityEdgesAreShorter) {
  Edge t, g, i;
  t.to_child = Affine::translate({1, 2, 3});
  g.to_child = Affine::rotate({0, 0, 1}, 30);
  ByteWriter a, b, c;
  encode_edge(t, a);
  encode_edge(g, b);
  encode_edge(i, c);
  EXPECT_EQ(b.str().size() - a.str().size(), 9u * 8u);
  EXPECT_EQ(a.str().size() - c.str().size(), 3u * 8u);
  // A translation by -0 is not the identity: its bits come back.
  Edge z;
  z.to_child = Affine::translate({-0.0, 0, 0});
  ByteWriter w;
  encode_edge(z, w);
  ByteReader r(w.str(), "edge");
  EXPECT_TRUE(std::signbit(decode_edge(r).to_child.m[0][3]));
}

TEST(StoreFormat, ClustersRoundTripAndRemapIds) {
  std::vector<Node> nodes = random_nodes(11, 40);
  std::string blob = cluster_of_nodes(5, nodes);
  std::vector<Node> back = decode_cluster(5, blob, "c");
  ASSERT_EQ(back.size(), nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i) expect_same(nodes[i], back[i]);

  // Child ids written through a table.
  Node parent;
  Edge e;
  e.child = 2;
  parent.children.push_back(e);
  e.child = 0;
  parent.children.push_back(e);
  std::vector<NodeId> table = {stored_id(9, 1), 0, stored_id(3, 7)};
  const Node* p = &parent;
  std::vector<Node> remapped = decode_cluster(1, encode_cluster(1, {&p, 1}, IdRemap{&table}), "c");
  EXPECT_EQ(remapped[0].children.id(0), stored_id(3, 7));
  EXPECT_EQ(remapped[0].children.id(1), stored_id(9, 1));
}

TEST(StoreFormat, EveryFlippedBitIsCaught) {
  std::vector<Node> nodes = random_nodes(3, 6);
  const std::string blob = cluster_of_nodes(42, nodes);
  for (size_t i = 0; i < blob.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      std::string bad = blob;
      bad[i] = static_cast<char>(bad[i] ^ (1 << bit));
      EXPECT_THROW(decode_cluster(42, bad, "c"), StoreError) << "byte " << i << " bit " << bit;
    }
  }
}

TEST(StoreFormat, AClusterUnderAnotherIdIsCaught) {
  std::string blob = cluster_of_nodes(42, random_nodes(4, 3));
  EXPECT_NO_THROW(decode_cluster(42, blob, "c"));
  EXPECT_THROW(decode_cluster(43, blob, "c"), StoreError);
}

TEST(StoreFormat, TruncatedOrGarbageDataIsAnErrorNotACrash) {
  std::string blob = cluster_of_nodes(1, random_nodes(5, 10));
  for (size_t n = 0; n < blob.size(); n += 7)
    EXPECT_THROW(decode_cluster(1, blob.substr(0, n), "c"), StoreError);
  // Records decoded without a checksum in front of them: every prefix and
  // random bytes end in an error, never in a read past the end.
  test::Rng r(9);
  ByteWriter w;
  encode_node(random_nodes(6, 1)[0], w);
  for (size_t n = 0; n < w.str().size(); ++n) {
    ByteReader in(std::string_view(w.str()).substr(0, n), "rec");
    EXPECT_THROW(decode_node(in), StoreError);
  }
  for (int k = 0; k < 2000; ++k) {
    std::string junk(static_cast<size_t>(r.integer(0, 300)), '\0');
    for (char& c : junk) c = static_cast<char>(r.integer(0, 255));
    ByteReader in(junk, "junk");
    try {
      decode_node(in);
    } catch (const StoreError&) {
    }
  }
}

TEST(StoreFormat, RootEdgeHasItsOwnChecksum) {
  Edge e;
  e.to_child = Affine::rotate({1, 1, 0}, 12);
  e.child = stored_id(3, 4);
  std::string blob = encode_root(e);
  EXPECT_EQ(decode_root(blob, "root").child, e.child);
  blob[10] = static_cast<char>(blob[10] ^ 4);
  EXPECT_THROW(decode_root(blob, "root"), StoreError);
}

TEST(StoreFormat, StoredIdsNeverSetTheDerivedBit) {
  NodeId id = stored_id(kMaxClusterId, kMaxSlots - 1);
  EXPECT_EQ(id >> 63, 0u);
  EXPECT_EQ(cluster_of(id), kMaxClusterId);
  EXPECT_EQ(slot_of(id), kMaxSlots - 1);
}

// A DAG: a root over groups over shared leaves.
struct Dag {
  MemoryGraph g;
  NodeId root = kNoNode;
};

void make_dag(Dag& d, int groups, int leaves_per_group) {
  Node leaf;
  leaf.kind = NodeKind::Terminal;
  std::vector<NodeId> leaves;
  for (int i = 0; i < leaves_per_group; ++i) leaves.push_back(d.g.add(leaf));
  Node top;
  for (int k = 0; k < groups; ++k) {
    Node group;
    for (NodeId l : leaves) group.children.push_back(Edge{Affine{}, l, {}, {}});
    top.children.push_back(Edge{Affine{}, d.g.add(group), {}, {}});
  }
  d.root = d.g.add(top);
}

TEST(ClusterPlan, EveryNodeOnceTopFirstWithinTarget) {
  Dag d;
  make_dag(d, 60, 20);
  const uint64_t target = 4096;
  auto plan = plan_clusters(d.g, d.root, target);
  ASSERT_FALSE(plan.empty());
  EXPECT_EQ(plan[0][0], d.root);
  std::set<NodeId> seen;
  for (const auto& c : plan) {
    size_t bytes = 0;
    for (NodeId id : c) {
      EXPECT_TRUE(seen.insert(id).second) << "node " << id << " placed twice";
      bytes += encoded_size(d.g.at(id));
    }
    if (c.size() > 1) {
      EXPECT_LE(bytes, target);
    }
  }
  EXPECT_EQ(seen.size(), d.g.size());
  // Shared leaves are placed once though reached from 60 parents, and the
  // clusters are filled: not far more of them than the bytes need.
  size_t total = 0;
  for (NodeId id = 0; id < d.g.end_id(); ++id) total += encoded_size(d.g.at(id));
  EXPECT_LE(plan.size(), 2 * (total / target + 1));
}

TEST(ClusterPlan, UnreachedNodesStillGetPlaced) {
  Dag d;
  make_dag(d, 3, 4);
  Node orphan;
  orphan.kind = NodeKind::Terminal;
  d.g.add(orphan);
  auto plan = plan_clusters(d.g, d.root, 1 << 20);
  size_t n = 0;
  for (const auto& c : plan) n += c.size();
  EXPECT_EQ(n, d.g.size());
}

}  // namespace
}  // namespace boxwood
