// Automatic sharing: finds pieces that are copies of one another under a
// rigid motion and a uniform scale, so each is stored once behind edges.
// Each piece is put in a canonical pose — centred on its mean, scaled to unit
// RMS radius, turned onto its principal axes (signs fixed by the third
// moments; by the piece's own first vertices when its axes are ambiguous, as
// for a cube) — and candidates with equal coarse keys are then compared
// exactly: the same topology, and every vertex and normal within a tolerance.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "core/affine.h"

namespace boxwood {

struct Piece {
  std::vector<Vec3> points;        // the vertices, in order of first use
  std::vector<uint32_t> topology;  // face sizes, local corner indices, materials: equal or not
  std::vector<Vec3> normals;       // per corner (zero where none); they turn with the piece
};

struct ShareOptions {
  // Largest vertex distance, relative to the piece's RMS radius, still taken
  // for "the same" (a file's decimal rounding of rotated copies).
  double tolerance = 1e-5;
};

struct Copies {
  // For each piece: the first piece it is a copy of (itself when it is the
  // first of its kind), and the map from that piece's frame onto this one.
  std::vector<uint32_t> original;
  std::vector<Affine> place;
  size_t copies = 0;  // pieces whose original is another piece
};

Copies find_copies(std::span<const Piece> pieces, const ShareOptions& o);

// The similarity map (rotation, uniform scale, translation) that puts piece
// `from` onto piece `to` vertex by vertex, when there is one within the
// tolerance; used by find_copies and open for tests.
bool match_pieces(const Piece& from, const Piece& to, double tolerance, Affine* place);

}  // namespace boxwood
