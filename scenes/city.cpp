#include "scenes/city.h"

#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>

#include "base/hash.h"
#include "scenes/definition_types.h"

namespace boxwood {

namespace {

struct Rng {
  SplitMix64 s;
  uint64_t next() { return s.next(); }
  int below(int n) { return static_cast<int>(next() % static_cast<uint64_t>(n)); }
};

Affine T(double x, double y, double z) {
  return Affine::translate({x, y, z});
}
Affine Rz(double deg) {
  return Affine::rotate({0, 0, 1}, deg);
}
Affine operator*(const Affine& a, const Affine& b) {
  return compose(a, b);
}

constexpr double kBlock = 80, kStreet = 10, kPitch = kBlock + kStreet;
constexpr int kBlocksPerSide = 8;
static_assert(kPitch * kBlocksPerSide == kDistrictSize);

class CityBuilder {
 public:
  CityBuilder(GeneratorContext& ctx, const CityOptions& o) : ctx_(ctx), b_(ctx.builder), o_(o) {
    auto mat = [&](const char* name, Color d, double spec = 0, double refl = 0) {
      Material m;
      m.diffuse = d;
      m.specular = spec;
      m.reflect = refl;
      m.shininess = 48;
      return ctx_.material(name, m);
    };
    brick_ = mat("city.brick", {0.50, 0.25, 0.18});
    concrete_ = mat("city.concrete", {0.68, 0.66, 0.62});
    stone_ = mat("city.stone", {0.62, 0.58, 0.48});
    window_ = mat("city.window", {0.10, 0.14, 0.20}, 0.6, 0.15);
    glass_ = mat("city.glass", {0.18, 0.26, 0.32}, 0.8, 0.35);
    roof_ = mat("city.roof", {0.30, 0.16, 0.12});
    door_ = mat("city.door", {0.28, 0.16, 0.08});
    asphalt_ = mat("city.asphalt", {0.16, 0.16, 0.17});
    sidewalk_ = mat("city.sidewalk", {0.52, 0.52, 0.49});
    grass_ = mat("city.grass", {0.22, 0.42, 0.18});
    water_ = mat("city.water", {0.06, 0.12, 0.18}, 0.9, 0.55);
    steel_ = mat("city.steel", {0.30, 0.30, 0.33}, 0.4);
  }

  Part city() {
    if (o_.size == 0) return district(0);
    return quadrant(o_.size, 0);
  }

 private:
  // In shared mode a description is made once per key; in unique mode every
  // use makes its own (except `always`-shared leaves such as the window).
  Part shared(const std::string& key, const std::function<Part()>& make, bool always = false) {
    if (o_.unique && !always) return make();
    auto it = memo_.find(key);
    if (it != memo_.end()) return it->second;
    return memo_[key] = make();
  }

  Part box(Vec3 size, uint32_t m) {
    return shared("box" + std::to_string(size.x) + "," + std::to_string(size.y) + "," +
                      std::to_string(size.z) + "/" + std::to_string(m),
                  [&] { return b_.cuboid(size, m); });
  }

  Part window(double w, double h) {
    return shared(
        "win" + std::to_string(w) + "x" + std::to_string(h), [&] { return b_.rect(w, h, window_); },
        true);
  }

  // A grid of windows on a wall in the plane y = 0 facing -y, x along the wall,
  // z up from the wall's foot: floors of strips, strips of windows.
  Part facade(double width, double height, double floor_h, double pitch, double win_w, double win_h,
              double sill) {
    int per_floor = std::max(1, static_cast<int>(std::floor(width / pitch)));
    int floors = std::max(1, static_cast<int>(std::floor(height / floor_h)));
    std::string key = "facade" + std::to_string(width) + "/" + std::to_string(height) + "/" +
                      std::to_string(floor_h) + "/" + std::to_string(pitch);
    return shared(key, [&] {
      Part w = window(win_w, win_h);
      Part strip = shared(key + "strip", [&] {
        std::vector<Placed> ws;
        double x0 = -(per_floor - 1) * pitch / 2;
        for (int i = 0; i < per_floor; ++i)
          ws.push_back({w, T(x0 + i * pitch, 0, 0) * Affine::rotate({1, 0, 0}, 90)});
        return b_.group(ws);
      });
      // Floors in stacks of about √floors: a wide, shallow hierarchy, as the
      // paper recommends, instead of one long list of strips.
      int per_stack = std::max(1, static_cast<int>(std::lround(std::sqrt(floors))));
      std::vector<Placed> stacks;
      for (int f0 = 0; f0 < floors; f0 += per_stack) {
        int n = std::min(per_stack, floors - f0);
        Part stack = shared(key + "stack" + std::to_string(n), [&] {
          std::vector<Placed> rows;
          for (int f = 0; f < n; ++f) rows.push_back({strip, T(0, 0, f * floor_h)});
          return b_.group(rows);
        });
        stacks.push_back({stack, T(0, 0, f0 * floor_h + sill + win_h / 2)});
      }
      return b_.group(stacks);
    });
  }

  // Windows on all four walls of a w×d body, 5 cm proud of the walls.
  void windows_around(std::vector<Placed>& out, double w, double d, double h, double z0,
                      double floor_h, double pitch, double win_w, double win_h) {
    const double proud = 0.05;
    Part front = facade(w - 2, h - 1, floor_h, pitch, win_w, win_h, 1.0);
    Part side = facade(d - 2, h - 1, floor_h, pitch, win_w, win_h, 1.0);
    out.push_back({front, T(0, -d / 2 - proud, z0)});
    out.push_back({front, T(0, d / 2 + proud, z0) * Rz(180)});
    out.push_back({side, T(w / 2 + proud, 0, z0) * Rz(90)});
    out.push_back({side, T(-w / 2 - proud, 0, z0) * Rz(-90)});
  }

  // A square pyramid of four shared triangles, base side s at z = 0, apex at h.
  Part pyramid(double s, double h, uint32_t m) {
    return shared("pyr" + std::to_string(s) + "/" + std::to_string(h) + "/" + std::to_string(m),
                  [&] {
                    std::array<Vec3, 3> tri{{{-s / 2, -s / 2, 0}, {s / 2, -s / 2, 0}, {0, 0, h}}};
                    Part t = b_.polygon(tri, m);
                    std::vector<Placed> faces;
                    for (int k = 0; k < 4; ++k) faces.push_back({t, Rz(90.0 * k)});
                    return b_.group(faces);
                  });
  }

  // A gabled roof over a w×d footprint at height z0, ridge along y, rise r.
  void gable_roof(std::vector<Placed>& out, double w, double d, double z0, double r,
                  const Affine& at = Affine::identity()) {
    double slope = std::hypot(w / 2, r);
    double tilt = std::atan2(r, w / 2) * 180 / std::numbers::pi;
    Part plane = shared("roofplane" + std::to_string(slope) + "/" + std::to_string(d),
                        [&] { return b_.rect(slope, d, roof_); });
    out.push_back({plane, at * T(-w / 4, 0, z0 + r / 2) * Affine::rotate({0, 1, 0}, -tilt)});
    out.push_back({plane, at * T(w / 4, 0, z0 + r / 2) * Affine::rotate({0, 1, 0}, tilt)});
    Part gable = shared("gable" + std::to_string(w) + "/" + std::to_string(r), [&] {
      std::array<Vec3, 3> tri{{{-w / 2, 0, 0}, {w / 2, 0, 0}, {0, 0, r}}};
      return b_.polygon(tri, brick_);
    });
    out.push_back({gable, at * T(0, -d / 2, z0)});  // the triangle faces -y
    out.push_back({gable, at * T(0, d / 2, z0) * Rz(180)});
  }

  // An arch-topped door (a convex pentagon) on the wall y = y0 facing -y.
  Part door() {
    return shared(
        "door",
        [&] {
          std::array<Vec3, 5> p{
              {{-0.6, 0, 0}, {0.6, 0, 0}, {0.6, 0, 2.0}, {0, 0, 2.5}, {-0.6, 0, 2.0}}};
          return b_.polygon(p, door_);
        },
        true);
  }

  Part office(double w, double d, double h) {
    return shared("office" + std::to_string(w) + std::to_string(d) + std::to_string(h), [&] {
      std::vector<Placed> parts{{box({w, d, h}, concrete_), T(0, 0, h / 2)},
                                {box({6, 6, 4}, concrete_), T(0, 0, h + 2)},
                                {door(), T(0, -d / 2 - 0.05, 0)}};
      windows_around(parts, w, d, h, 0, 3.6, 3.0, 1.6, 2.0);
      return b_.group(parts);
    });
  }

  Part skyscraper() {
    return shared("sky", [&] {
      std::vector<Placed> parts{{box({36, 36, 40}, stone_), T(0, 0, 20)},
                                {box({24, 24, 80}, stone_), T(0, 0, 80)},
                                {pyramid(24, 24, steel_), T(0, 0, 120)},
                                {door(), T(0, -18.05, 0)}};
      windows_around(parts, 36, 36, 40, 0, 3.6, 3.0, 1.6, 2.2);
      windows_around(parts, 24, 24, 80, 40, 3.6, 3.0, 1.6, 2.2);
      return b_.group(parts);
    });
  }

  Part glass_tower() {
    return shared("glass", [&] {
      std::vector<Placed> parts{{box({30, 30, 70}, glass_), T(0, 0, 35)}};
      for (int i = 0; i < 4; ++i) {
        double sx = (i & 1) ? 11 : -11, sy = (i & 2) ? 11 : -11;
        parts.push_back({pyramid(8, 14, glass_), T(sx, sy, 70)});
      }
      parts.push_back({pyramid(10, 24, glass_), T(0, 0, 70)});
      return b_.group(parts);
    });
  }

  Part house() {
    return shared("house", [&] {
      std::vector<Placed> parts{{box({8, 12, 7}, brick_), T(0, 0, 3.5)}};
      gable_roof(parts, 8, 12, 7, 3);
      parts.push_back({door(), T(-2, -6.05, 0)});
      Part row = facade(6, 6, 3.2, 3.0, 1.1, 1.6, 1.0);
      parts.push_back({row, T(0, 6.05, 0) * Rz(180)});
      Part upper = facade(6, 3, 3.2, 3.0, 1.1, 1.6, 0.5);
      parts.push_back({upper, T(0, -6.05, 3.4)});
      return b_.group(parts);
    });
  }

  Part row_houses() {
    return shared("rowhouses", [&] {
      std::vector<Placed> parts;
      Part h = house();
      for (int i = 0; i < 4; ++i) parts.push_back({h, T(-12 + 8 * i, 0, 0)});
      return b_.group(parts);
    });
  }

  Part church() {
    return shared("church", [&] {
      std::vector<Placed> parts{{box({14, 28, 12}, stone_), T(0, 2, 6)},
                                {box({8, 8, 30}, stone_), T(0, -14, 15)},
                                {pyramid(8, 16, roof_), T(0, -14, 30)},
                                {door(), T(0, -18.05, 0)}};
      gable_roof(parts, 14, 28, 12, 6, T(0, 2, 0));
      std::vector<Vec3> rose;
      for (int k = 0; k < 8; ++k) {
        double a = (k + 0.5) * std::numbers::pi / 4;
        rose.push_back({1.5 * std::cos(a), 0, 1.5 * std::sin(a)});
      }
      parts.push_back(
          {shared("rose", [&] { return b_.polygon(rose, window_); }), T(0, -18.05, 22)});
      Part tall = facade(10, 9, 9, 3.5, 1.4, 5, 2);
      parts.push_back({tall, T(7.05, 2, 0) * Rz(90)});
      parts.push_back({tall, T(-7.05, 2, 0) * Rz(-90)});
      return b_.group(parts);
    });
  }

  Part mill() {
    return shared("mill", [&] {
      std::vector<Placed> parts{{box({40, 24, 14}, brick_), T(0, 0, 7)}};
      for (int i = 0; i < 3; ++i)
        parts.push_back({box({2.5, 2.5, 32}, brick_), T(-12 + 12 * i, 6, 30)});
      windows_around(parts, 40, 24, 14, 0, 6, 4, 2.5, 3.5);
      return b_.group(parts);
    });
  }

  Part park() {
    return shared("park", [&] {
      std::vector<Placed> parts{{b_.rect(34, 34, grass_), T(0, 0, 0.05)}};
      return b_.group(parts);
    });
  }

  Part building(int kind) {
    switch (kind) {
      case 0:
        return office(24, 24, 60);
      case 1:
        return office(30, 20, 90);
      case 2:
        return skyscraper();
      case 3:
        return glass_tower();
      case 4:
        return row_houses();
      case 5:
        return church();
      case 6:
        return mill();
      case 7:
        return office(20, 20, 24);
      default:
        return park();
    }
  }

  // A block: a sidewalk slab with four lots, each a building turned to a street.
  Part block(int layout) {
    return shared("block" + std::to_string(layout), [&] {
      Rng r{o_.seed * 7919ull + static_cast<uint64_t>(layout)};
      std::vector<Placed> parts{
          {shared("sidewalk", [&] { return b_.rect(kBlock, kBlock, sidewalk_); }), T(0, 0, 0.02)}};
      for (int lot = 0; lot < 4; ++lot) {
        double x = (lot & 1) ? 20 : -20, y = (lot & 2) ? 20 : -20;
        // Downtown (layout < 4) is tall; the rest is houses, churches, mills, parks.
        static constexpr int downtown[] = {0, 1, 2, 3, 7, 0, 1, 7};
        static constexpr int town[] = {4, 4, 4, 5, 6, 7, 8, 4, 6, 0};
        int kind = layout < 4 ? downtown[r.below(8)] : town[r.below(10)];
        double facing = (lot & 2) ? 180 : 0;  // towards the nearer street
        parts.push_back({building(kind), T(x, y, 0) * Rz(facing)});
      }
      return b_.group(parts);
    });
  }

  Part bridge() {
    return shared("bridge", [&] {
      std::vector<Placed> parts{{box({12, 96, 1}, steel_), T(0, 0, 4)}};
      for (int s : {-1, 1}) {
        parts.push_back({box({1, 1, 14}, steel_), T(5.5 * s, -20, 7)});
        parts.push_back({box({1, 1, 14}, steel_), T(5.5 * s, 20, 7)});
        parts.push_back({box({1, 40, 1}, steel_), T(5.5 * s, 0, 13.5)});
      }
      return b_.group(parts);
    });
  }

  // One district: 8×8 blocks on a street grid; variant 0 has a river with
  // bridges where its southern row of blocks would be.
  Part district(int variant) {
    return shared("district" + std::to_string(variant), [&] {
      Rng r{o_.seed * 104729ull + static_cast<uint64_t>(variant) * 31ull};
      bool river = variant == 0;
      std::vector<Placed> rows;
      for (int j = river ? 1 : 0; j < kBlocksPerSide; ++j) {
        std::string row_key = "row" + std::to_string(variant) + "/" + std::to_string(j);
        Part row = shared(row_key, [&] {
          std::vector<Placed> blocks;
          for (int i = 0; i < kBlocksPerSide; ++i) {
            // The middle of the district is downtown.
            double cx = i - 3.5, cy = j - 3.5;
            bool downtown = cx * cx + cy * cy < 5;
            int layout = downtown ? r.below(4) : 4 + r.below(6);
            blocks.push_back({block(layout), T(-kDistrictSize / 2 + kPitch * (i + 0.5), 0, 0)});
          }
          return b_.group(blocks);
        });
        rows.push_back({row, T(0, -kDistrictSize / 2 + kPitch * (j + 0.5), 0)});
      }
      double ground_y0 = river ? -kDistrictSize / 2 + kPitch : -kDistrictSize / 2;
      double ground_h = kDistrictSize / 2 - ground_y0;
      rows.push_back(
          {b_.rect(kDistrictSize, ground_h, asphalt_), T(0, ground_y0 + ground_h / 2, 0)});
      if (river) {
        rows.push_back(
            {b_.rect(kDistrictSize, kPitch, water_), T(0, -kDistrictSize / 2 + kPitch / 2, -0.8)});
        for (double x : {-kPitch * 2, kPitch * 2})
          rows.push_back({bridge(), T(x, -kDistrictSize / 2 + kPitch / 2, 0)});
      }
      return b_.group(rows);
    });
  }

  // 4^level districts: a quadrant of four quadrants, district (0, 0) at the origin.
  Part quadrant(int level, int index) {
    if (level == 0) {
      // A district is a whole piece: a streaming build writes it out now.
      Part d = district(o_.unique ? index : index % 4);
      b_.checkpoint(d);
      return d;
    }
    std::string key = "quad" + std::to_string(level);
    auto make = [&] {
      double s = kDistrictSize * std::pow(2.0, level - 1);
      std::vector<Placed> q;
      for (int k = 0; k < 4; ++k)
        q.push_back({quadrant(level - 1, index * 4 + k), T((k & 1) * s, (k >> 1) * s, 0)});
      return b_.group(q);
    };
    // Level 1 holds the four district variants; above it, quadrants repeat.
    return shared(key, make);
  }

  GeneratorContext& ctx_;
  GraphBuilder& b_;
  CityOptions o_;
  std::map<std::string, Part> memo_;
  uint32_t brick_, concrete_, stone_, window_, glass_, roof_, door_, asphalt_, sidewalk_, grass_,
      water_, steel_;
};

}  // namespace

Part build_city(GeneratorContext& ctx, const CityOptions& o) {
  return CityBuilder(ctx, o).city();
}

// The scene format's "city" definition: {"type": "city", "size", "seed", "unique"}.
Part read_city(SceneReader& r, const Json& def, const std::string& w) {
  r.only_keys(def, w, {"type", "size", "seed", "unique"});
  CityOptions o;
  o.size = r.integer_or(def, "size", 0, 0, 12, w);
  o.seed = static_cast<uint32_t>(r.number_or(def, "seed", o.seed, w));
  o.unique = r.boolean_or(def, "unique", o.unique, w);
  GeneratorContext ctx{r.builder(), [&r](const std::string& name, const Material& m) {
                         return r.generated_material(name, m);
                       }};
  return build_city(ctx, o);
}

}  // namespace boxwood
