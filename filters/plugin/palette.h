// The colours of everything the plugin writes, in one place (index 0 convex, 1 concave): the
// regions as the paper's Fig. 8 (red convex, blue concave, purple in both), the smooth boundaries
// darker, the feature curves (ridges red, ravines blue).
#pragma once

#include <vcg/space/color4.h>

namespace featreg::palette {

inline const vcg::Color4b kSurface(200, 200, 200, 255);
inline const vcg::Color4b kRegion[2] = {vcg::Color4b(220, 45, 40, 255), vcg::Color4b(50, 95, 220, 255)};
inline const vcg::Color4b kBoth(150, 60, 175, 255);
inline const vcg::Color4b kBoundary[2] = {vcg::Color4b(110, 0, 0, 255), vcg::Color4b(0, 20, 100, 255)};
inline const vcg::Color4b kCurve[2] = {vcg::Color4b(220, 30, 30, 255), vcg::Color4b(30, 60, 220, 255)};

}  // namespace featreg::palette
