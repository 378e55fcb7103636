#include "store/record.h"

#include <cmath>

#include "core/terminal.h"
#include "store/crc32.h"
#include "store/format.h"

namespace boxwood {

namespace {

// The fewest bytes an edge, a half-plane, a face and a parameter take: a
// count that claims more of them than the bytes left could hold is damage, not
// a reason to allocate.
constexpr size_t kMinEdgeBytes = 1 + 1 + 3 * 8 + 7 * 8;
constexpr size_t kHalfPlaneBytes = 3 * 8;
constexpr size_t kMinFaceBytes = 12 * 4 + 2 * 4 + 1 + 1 + 1;

// How an edge's map is written (its flags byte).
enum MapCode : uint8_t { kMapGeneral = 0, kMapTranslation = 1, kMapIdentity = 2 };
// A face's flags byte: which optional parts follow.
enum FaceFlags : uint8_t { kFaceNormal = 1, kFacePlane = 2 };

template <class Out>
void put_vec3(Out& out, Vec3 v) {
  out.f64(v.x);
  out.f64(v.y);
  out.f64(v.z);
}

Vec3 get_vec3(ByteReader& in) {
  Vec3 v;
  v.x = in.f64();
  v.y = in.f64();
  v.z = in.f64();
  return v;
}

template <class Out>
void put_summary(Out& out, const Summary& s) {
  put_vec3(out, s.normal);
  put_vec3(out, s.albedo);
  out.f64(s.coverage);
}

Summary get_summary(ByteReader& in) {
  Summary s;
  s.normal = get_vec3(in);
  s.albedo = get_vec3(in);
  s.coverage = in.f64();
  return s;
}

bool linear_is_identity(const Affine& a) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (a.m[r][c] != (r == c ? 1.0 : 0.0)) return false;
  return true;
}

bool positive_zero(double v) {
  return v == 0 && !std::signbit(v);
}

template <class Out>
void put_edge(Out& out, const Edge& e, IdRemap remap) {
  Vec3 t = e.to_child.translation();
  bool translation_only = linear_is_identity(e.to_child);
  bool identity =
      translation_only && positive_zero(t.x) && positive_zero(t.y) && positive_zero(t.z);
  out.u8(identity ? kMapIdentity : translation_only ? kMapTranslation : kMapGeneral);
  if (identity) {
  } else if (translation_only) {
    put_vec3(out, t);
  } else {
    for (const auto& row : e.to_child.m)
      for (double v : row) out.f64(v);
  }
  out.varint(remap(e.child));
  put_vec3(out, e.child_half);
  put_summary(out, e.child_summary);
}

template <class Out>
void put_half_planes(Out& out, std::span<const HalfPlane> bounds) {
  out.varint(bounds.size());
  for (const HalfPlane& h : bounds) {
    out.f64(h.a);
    out.f64(h.b);
    out.f64(h.c);
  }
}

template <class Out>
void put_faces(Out& out, const FaceArray& fa) {
  out.varint(fa.size());
  for (size_t i = 0; i < fa.size(); ++i) {
    // A face's numbers are floats (core/face_array.h): written as they are.
    Face f = fa[i];
    for (const auto& row : f.to_face.m)
      for (double v : row) out.f32(static_cast<float>(v));
    out.f32(static_cast<float>(f.hu));
    out.f32(static_cast<float>(f.hv));
    out.varint(f.bounds.size());
    for (const HalfPlane& h : f.bounds) {
      out.f32(static_cast<float>(h.a));
      out.f32(static_cast<float>(h.b));
      out.f32(static_cast<float>(h.c));
    }
    out.varint(f.material);
    bool plain_normal = f.normal.x == 0 && f.normal.y == 0 && f.normal.z == 1 &&
                        !std::signbit(f.normal.x) && !std::signbit(f.normal.y);
    out.u8(static_cast<uint8_t>((plain_normal ? 0 : kFaceNormal) | (f.has_plane ? kFacePlane : 0)));
    if (!plain_normal) put_vec3(out, f.normal);
    if (f.has_plane)
      for (double q : f.plane) out.f64(q);
  }
}

template <class Out>
void put_node(Out& out, const Node& n, IdRemap remap) {
  if (!n.inline_children.empty())
    throw StoreError("an expansion's inline children cannot be stored");
  out.u8(static_cast<uint8_t>(n.kind));
  put_vec3(out, n.half);
  put_summary(out, n.summary);
  switch (n.kind) {
    case NodeKind::Interior:
      out.varint(n.children.size());
      for (const Edge& e : n.children) put_edge(out, e, remap);
      break;
    case NodeKind::Terminal:
      out.u8(static_cast<uint8_t>(n.terminal));
      put_vec3(out, n.normal);
      out.varint(n.material);
      put_half_planes(out, n.bounds);
      out.varint(n.params.size());
      for (double p : n.params) out.f64(p);
      if (n.terminal == TerminalKind::FaceArray) put_faces(out, n.faces);
      break;
    case NodeKind::Deferred:
      out.varint(n.expander);
      out.varint(n.material);
      out.varint(n.params.size());
      for (double p : n.params) out.f64(p);
      break;
  }
}

uint32_t get_u32_varint(ByteReader& in, const char* what) {
  uint64_t v = in.varint();
  if (v > 0xFFFFFFFFu) in.fail(std::string(what) + " out of range");
  return static_cast<uint32_t>(v);
}

// A count of items of at least `item_bytes` each, checked against what is left.
size_t get_count(ByteReader& in, size_t item_bytes, const char* what) {
  uint64_t n = in.varint();
  if (n > in.remaining() / item_bytes) in.fail(std::string("a ") + what + " count too large");
  return static_cast<size_t>(n);
}

void get_half_planes(ByteReader& in, std::vector<HalfPlane>* out) {
  out->resize(get_count(in, kHalfPlaneBytes, "half-plane"));
  for (HalfPlane& h : *out) {
    h.a = in.f64();
    h.b = in.f64();
    h.c = in.f64();
  }
}

void get_faces(ByteReader& in, FaceArray* out) {
  size_t n = get_count(in, kMinFaceBytes, "face");
  out->reserve(n);
  for (size_t i = 0; i < n; ++i) {
    Face f;
    for (auto& row : f.to_face.m)
      for (double& v : row) v = in.f32();
    f.hu = in.f32();
    f.hv = in.f32();
    f.bounds.resize(get_count(in, 3 * 4, "half-plane"));
    for (HalfPlane& h : f.bounds) {
      h.a = in.f32();
      h.b = in.f32();
      h.c = in.f32();
    }
    f.material = get_u32_varint(in, "a material index");
    uint8_t flags = in.u8();
    if (flags > (kFaceNormal | kFacePlane)) in.fail("unknown face flags");
    if (flags & kFaceNormal) f.normal = get_vec3(in);
    f.has_plane = (flags & kFacePlane) != 0;
    if (f.has_plane)
      for (double& q : f.plane) q = in.f64();
    out->push_back(f);
  }
}

// The bytes of `blob` before its trailing CRC-32, which must match them (the
// checksum being continued from `seed`).
std::string_view verified(std::string_view blob, uint32_t seed, std::string_view what) {
  if (blob.size() < 4) ByteReader(blob, what).fail("too short to hold a checksum");
  std::string_view body = blob.substr(0, blob.size() - 4);
  ByteReader tail(blob.substr(blob.size() - 4), what);
  if (crc32(body, seed) != tail.u32())
    throw StoreError(std::string(what) + ": damaged (checksum mismatch)");
  return body;
}

uint32_t id_seed(uint64_t cluster_id) {
  ByteWriter id;
  id.u64(cluster_id);
  return crc32(id.str());
}

}  // namespace

void encode_edge(const Edge& e, ByteWriter& out, IdRemap remap) {
  put_edge(out, e, remap);
}

Edge decode_edge(ByteReader& in) {
  Edge e;
  uint8_t code = in.u8();
  if (code > kMapIdentity) in.fail("an unknown edge map code");
  if (code == kMapTranslation) {
    e.to_child = Affine::translate(get_vec3(in));
  } else if (code == kMapGeneral) {
    for (auto& row : e.to_child.m)
      for (double& v : row) v = in.f64();
  }
  e.child = in.varint();
  e.child_half = get_vec3(in);
  e.child_summary = get_summary(in);
  return e;
}

void encode_node(const Node& n, ByteWriter& out, IdRemap remap) {
  put_node(out, n, remap);
}

size_t encoded_size(const Node& n) {
  ByteCounter c;
  put_node(c, n, {});
  return c.size();
}

Node decode_node(ByteReader& in) {
  Node n;
  uint8_t kind = in.u8();
  if (kind > static_cast<uint8_t>(NodeKind::Deferred)) in.fail("an unknown node kind");
  n.kind = static_cast<NodeKind>(kind);
  n.half = get_vec3(in);
  n.summary = get_summary(in);
  switch (n.kind) {
    case NodeKind::Interior: {
      size_t m = get_count(in, kMinEdgeBytes, "edge");
      n.children.reserve(m);
      for (size_t i = 0; i < m; ++i) n.children.push_back(decode_edge(in));
      break;
    }
    case NodeKind::Terminal: {
      uint8_t terminal = in.u8();
      if (terminal >= kTerminalKinds) in.fail("an unknown terminal kind");
      n.terminal = static_cast<TerminalKind>(terminal);
      n.normal = get_vec3(in);
      n.material = get_u32_varint(in, "a material index");
      get_half_planes(in, &n.bounds);
      n.params.resize(get_count(in, 8, "parameter"));
      for (double& p : n.params) p = in.f64();
      if (n.terminal == TerminalKind::FaceArray) get_faces(in, &n.faces);
      // Each kind's parameters are checked here, so a damaged record is
      // refused on reading rather than misread on a ray.
      if (std::string why = check_terminal(n); !why.empty()) in.fail(why);
      break;
    }
    case NodeKind::Deferred: {
      n.expander = get_u32_varint(in, "an expander id");
      n.material = get_u32_varint(in, "a material index");
      n.params.resize(get_count(in, 8, "parameter"));
      for (double& p : n.params) p = in.f64();
      break;
    }
  }
  return n;
}

std::string encode_cluster(uint64_t cluster_id, std::span<const Node* const> nodes, IdRemap remap) {
  if (nodes.empty() || nodes.size() > kMaxSlots)
    throw StoreError("a cluster holds 1 to 65536 nodes, not " + std::to_string(nodes.size()));
  ByteWriter out;
  out.u32(kClusterMagic);
  out.varint(nodes.size());
  ByteWriter record;
  for (const Node* n : nodes) {
    record = ByteWriter();
    encode_node(*n, record, remap);
    out.varint(record.str().size());
    out.bytes(record.str());
  }
  out.u32(crc32(out.str(), id_seed(cluster_id)));
  return out.take();
}

std::vector<Node> decode_cluster(uint64_t cluster_id, std::string_view blob,
                                 std::string_view what) {
  ByteReader b(verified(blob, id_seed(cluster_id), what), what);
  if (b.u32() != kClusterMagic) b.fail("not a cluster (bad magic)");
  uint64_t n = b.varint();
  if (n == 0 || n > kMaxSlots || n > b.remaining()) b.fail("a bad node count");
  std::vector<Node> nodes(static_cast<size_t>(n));
  for (Node& node : nodes) {
    uint64_t len = b.varint();
    if (len > b.remaining()) b.fail("a record runs past the end of its cluster");
    ByteReader r(b.bytes(static_cast<size_t>(len)), what);
    node = decode_node(r);
    if (r.remaining() != 0) r.fail("a record longer than its node");
  }
  if (b.remaining() != 0) b.fail("bytes after the last record");
  return nodes;
}

std::string encode_root(const Edge& root) {
  ByteWriter out;
  encode_edge(root, out);
  out.u32(crc32(out.str()));
  return out.take();
}

Edge decode_root(std::string_view blob, std::string_view what) {
  ByteReader b(verified(blob, 0, what), what);
  Edge e = decode_edge(b);
  if (b.remaining() != 0) b.fail("bytes after the root edge");
  return e;
}

}  // namespace boxwood
