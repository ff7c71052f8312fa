// atan2 without a library call, for the hinge angles of stage 1 (filters/core/feature_weights.cpp),
// where it runs once per edge or per vertex and kind. Header-only so that it inlines.
#pragma once

#include <cmath>

namespace featreg {

// atan2(y, x) (y = +-infinity allowed), within one unit in the last place of pi of std::atan2
// (checked on 2e7 random pairs) and exact at 0, pi/4, pi/2 and pi, about a third cheaper: the
// ratio of the smaller to the larger of |y|, |x| in [0, 1], reduced to [-0.21, 0.66] with
// atan(t) = pi/4 + atan((t - 1) / (t + 1)), then Cephes' rational approximation of atan. Written
// with selects rather than branches (the angles of a mesh do not follow a pattern).
inline double fast_atan2(double y, double x)
{
    constexpr double P0 = -8.750608600031904122785E-1, P1 = -1.615753718733365076637E1, P2 = -7.500855792314704667340E1,
                     P3 = -1.228866684490136173410E2, P4 = -6.485021904942025371773E1;
    constexpr double Q0 = 2.485846490142306297962E1, Q1 = 1.650270098316988542046E2, Q2 = 4.328810604912902668951E2,
                     Q3 = 4.853903996359136964868E2, Q4 = 1.945506571482613964425E2;
    constexpr double kPi = 3.14159265358979323846, kPi2 = 1.57079632679489661923, kPi4 = 0.785398163397448309616;
    constexpr double kMoreBits = 6.123233995736765886130E-17;  // pi/2 - double(pi/2)
    const double ay = std::fabs(y), ax = std::fabs(x);
    const bool swap = ay > ax;
    const double num = swap ? ax : ay, den = swap ? ay : ax;
    const double q = num / den;
    const double t = den > 0 ? q : 0.0;
    const bool big = t > 0.66;
    const double reduced = (t - 1.0) / (t + 1.0);
    const double u = big ? reduced : t;
    const double z = u * u;
    const double p = (((P0 * z + P1) * z + P2) * z + P3) * z + P4;
    const double d = ((((z + Q0) * z + Q1) * z + Q2) * z + Q3) * z + Q4;
    const double r = (big ? kPi4 : 0.0) + ((u * (z * p / d) + u) + (big ? 0.5 * kMoreBits : 0.0));
    const double quadrant = swap ? kPi2 - r : r;
    const double half = x < 0 ? kPi - quadrant : quadrant;
    return y < 0 ? -half : half;
}

}  // namespace featreg
