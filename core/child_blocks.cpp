#include "core/child_blocks.h"

namespace boxwood {

namespace {

bool linear_is_identity(const Affine& a) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (a.m[r][c] != (r == c ? 1.0 : 0.0)) return false;
  return true;
}

// Each row and column one entry ±1, the others zero.
bool linear_is_signed_permutation(const Affine& a) {
  int column_units[3] = {0, 0, 0};
  for (int r = 0; r < 3; ++r) {
    int row_units = 0;
    for (int c = 0; c < 3; ++c) {
      double v = a.m[r][c];
      if (v == 1.0 || v == -1.0) {
        ++row_units;
        ++column_units[c];
      } else if (v != 0.0) {
        return false;
      }
    }
    if (row_units != 1) return false;
  }
  return column_units[0] == 1 && column_units[1] == 1 && column_units[2] == 1;
}

void set_identity_lane(LinearBlock& l, int k) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) l.m[r][c][k] = r == c ? 1.0 : 0.0;
}

}  // namespace

ChildBlocks::ChildBlocks(const ChildBlocks& o)
    : s_(o.s_ ? std::make_unique<Storage>(*o.s_) : nullptr) {}

ChildBlocks& ChildBlocks::operator=(const ChildBlocks& o) {
  if (this != &o) s_ = o.s_ ? std::make_unique<Storage>(*o.s_) : nullptr;
  return *this;
}

Vec3 ChildBlocks::half(size_t i) const {
  const ChildBlock& b = block(i);
  size_t k = i % kBlockLanes;
  return {b.half[0][k], b.half[1][k], b.half[2][k]};
}

Affine ChildBlocks::to_child(size_t i) const {
  const ChildBlock& b = block(i);
  size_t k = i % kBlockLanes;
  Affine a;
  for (int r = 0; r < 3; ++r) {
    a.m[r][3] = b.shift[r][k];
    if (b.linear != kNoLinear)
      for (int c = 0; c < 3; ++c) a.m[r][c] = s_->linear[b.linear].m[r][c][k];
  }
  return a;
}

bool ChildBlocks::is_translation(size_t i) const {
  return block(i).linear == kNoLinear || linear_is_identity(to_child(i));
}

Edge ChildBlocks::operator[](size_t i) const {
  return {to_child(i), id(i), half(i), summary(i)};
}

void ChildBlocks::reserve(size_t n) {
  if (!s_) s_ = std::make_unique<Storage>();
  s_->blocks.reserve((n + kBlockLanes - 1) / kBlockLanes);
  s_->summaries.reserve(n);
}

// Spare lanes repeat the last child: lanes are independent, so a full step
// over them gives each real child the bits it would have alone.
void ChildBlocks::fill_spares(ChildBlock& b) {
  uint32_t last = b.lanes - 1;
  for (uint32_t k = b.lanes; k < kBlockLanes; ++k) {
    for (int a = 0; a < 3; ++a) {
      b.half[a][k] = b.half[a][last];
      b.shift[a][k] = b.shift[a][last];
    }
    b.id[k] = b.id[last];
    if (b.linear != kNoLinear) {
      LinearBlock& l = s_->linear[b.linear];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) l.m[r][c][k] = l.m[r][c][last];
    }
  }
}

void ChildBlocks::push_back(const Edge& e) {
  if (!s_) s_ = std::make_unique<Storage>();
  Storage& s = *s_;
  uint32_t k = s.size % kBlockLanes;
  if (k == 0) {
    ChildBlock b{};
    b.linear = kNoLinear;
    b.lanes = 0;
    b.permutations = 1;
    s.blocks.push_back(b);
  }
  ChildBlock& b = s.blocks.back();
  bool general = !linear_is_identity(e.to_child);
  if (general && !linear_is_signed_permutation(e.to_child)) b.permutations = 0;
  if (general && b.linear == kNoLinear) {
    // The block's earlier translations become identity lanes of a general block.
    b.linear = static_cast<uint32_t>(s.linear.size());
    s.linear.emplace_back();
    for (uint32_t j = 0; j < kBlockLanes; ++j)
      set_identity_lane(s.linear.back(), static_cast<int>(j));
  }
  for (int a = 0; a < 3; ++a) {
    b.half[a][k] = e.child_half[a];
    b.shift[a][k] = e.to_child.m[a][3];
  }
  b.id[k] = e.child;
  if (b.linear != kNoLinear) {
    LinearBlock& l = s.linear[b.linear];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) l.m[r][c][k] = e.to_child.m[r][c];
  }
  b.lanes = k + 1;
  fill_spares(b);
  s.summaries.push_back(e.child_summary);
  s.size++;
}

void ChildBlocks::set(size_t i, const Edge& e) {
  std::vector<Edge> all(begin(), end());
  all.at(i) = e;
  clear();
  reserve(all.size());
  for (const Edge& x : all) push_back(x);
}

void ChildBlocks::erase(size_t i) {
  std::vector<Edge> all(begin(), end());
  all.erase(all.begin() + static_cast<std::ptrdiff_t>(i));
  clear();
  if (all.empty()) return;
  reserve(all.size());
  for (const Edge& x : all) push_back(x);
}

size_t ChildBlocks::bytes() const {
  if (!s_) return 0;
  return sizeof(Storage) + s_->blocks.capacity() * sizeof(ChildBlock) +
         s_->linear.capacity() * sizeof(LinearBlock) + s_->summaries.capacity() * sizeof(Summary);
}

}  // namespace boxwood
