// A minimal 3D vector for the core's geometry (points and directions read from V).
#pragma once

#include <cmath>
#include <vector>

namespace featreg {

struct P3 {
    double x = 0, y = 0, z = 0;
};
inline P3 operator+(P3 a, P3 b)
{
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline P3 operator-(P3 a, P3 b)
{
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline P3 operator*(double s, P3 a)
{
    return {s * a.x, s * a.y, s * a.z};
}
inline double dot(P3 a, P3 b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline P3 cross(P3 a, P3 b)
{
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(P3 a)
{
    return std::sqrt(dot(a, a));
}
// Vertex i of the coordinate array V (3 doubles per vertex).
inline P3 at(const std::vector<double>& V, int i)
{
    return {V[3 * i], V[3 * i + 1], V[3 * i + 2]};
}
inline P3 at(const double* V, int i)
{
    return {V[3 * i], V[3 * i + 1], V[3 * i + 2]};
}

}  // namespace featreg
