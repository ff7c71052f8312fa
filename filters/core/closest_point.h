// Nearest points on segments and triangles, for stage 4 (filters/core/feature_curves.cpp): the
// seeds of the distance to a region's contour and the projection of the smoothed curve points
// onto the surface. Header-only so that the projection inlines into the smoothing sweeps.
#pragma once

#include <algorithm>

#include "vec3.h"

namespace featreg {

// Distance from p to the segment [a, b] (to a when a == b).
inline double segment_distance(P3 p, P3 a, P3 b)
{
    const P3 d = b - a;
    const double dd = dot(d, d);
    const double s = dd > 0 ? std::clamp(dot(p - a, d) / dd, 0.0, 1.0) : 0.0;
    return norm(p - (a + s * d));
}

// The point of triangle (a, b, c) nearest to p (Ericson, Real-Time Collision Detection, 5.1.5),
// returned as a barycentric combination of the corners so that it lies on the triangle; ab, ac
// and ap are b - a, c - a and p - a (a caller that projects many points onto one triangle keeps
// ab and ac). A corner or an edge point is returned when p is nearest to it, the corner itself
// for a corner.
inline P3 closest_on_triangle(P3 p, P3 a, P3 b, P3 c, P3 ab, P3 ac, P3 ap)
{
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return a;
    const P3 bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        const double s = d1 / (d1 - d3);
        return (1 - s) * a + s * b;
    }
    const P3 cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        const double s = d2 / (d2 - d6);
        return (1 - s) * a + s * c;
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        const double s = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (1 - s) * b + s * c;
    }
    const double denom = 1 / (va + vb + vc);
    const double v = vb * denom, w = vc * denom;
    return (1 - v - w) * a + v * b + w * c;
}

}  // namespace featreg
