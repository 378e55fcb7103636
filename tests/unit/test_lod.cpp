// Resolution clipping: with lod > 0 the search stops at nodes smaller than
// the pixel footprint and shades their summaries. It must do less work and
// keep the image close to the fully searched one.
#include <gtest/gtest.h>

#include "core/render.h"
#include "scenes/builtin.h"

namespace boxwood {
namespace {

RenderResult render_city(double lod) {
  static const Scene s = load_builtin("city");
  RenderSettings rs;
  rs.width = 160;
  rs.height = 120;
  rs.lod_px = lod;
  return render(s, s.views.front(), rs);
}

TEST(ResolutionClipping, ClipsDoesLessWorkAndStaysClose) {
  RenderResult full = render_city(0);
  EXPECT_EQ(full.counters.clipped, 0u);
  for (double lod : {1.0, 2.0}) {
    RenderResult clipped = render_city(lod);
    EXPECT_GT(clipped.counters.clipped, 0u) << lod;
    EXPECT_LT(clipped.counters.total_box_tests(), full.counters.total_box_tests()) << lod;
    double e = rmse(clipped.image, full.image);
    std::printf("lod %.0f: clipped %llu, box tests %llu vs %llu, rmse %.4f\n", lod,
                static_cast<unsigned long long>(clipped.counters.clipped),
                static_cast<unsigned long long>(clipped.counters.total_box_tests()),
                static_cast<unsigned long long>(full.counters.total_box_tests()), e);
    EXPECT_LT(e, 0.05) << lod;
  }
}

TEST(ResolutionClipping, MoreClippingAtCoarserLod) {
  RenderResult a = render_city(1), b = render_city(4);
  EXPECT_GT(b.counters.clipped, a.counters.clipped);
  EXPECT_LT(b.counters.total_box_tests(), a.counters.total_box_tests());
}

}  // namespace
}  // namespace boxwood
