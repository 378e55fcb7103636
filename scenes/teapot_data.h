// The Newell teapot's 32 patches in .bpt text (compiled in from scenes/teapot.bpt).
#pragma once

namespace boxwood {
extern const char* const kTeapotBpt;
}  // namespace boxwood
