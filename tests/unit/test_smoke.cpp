#include <gtest/gtest.h>

#include "scenes/builtin.h"

namespace boxwood {

TEST(BuiltinCity, DefaultSizeReproducesThePapersCounts) {
  Scene s = load_builtin("city");
  EXPECT_GT(s.counts.terminal_instanced, 38000u);
  EXPECT_LT(s.counts.terminal_stored, 600u);
}

}  // namespace boxwood
