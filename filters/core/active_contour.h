// The active contour of stage 3 (smooth_regions.h, paper §5): a loop's internal energy I(C)
// (Eq. 17-19) as a box-constrained quadratic programme in its t's and its exact minimiser
// (banded_qp.h), the live contour that the greedy moves edit (loops of points), the stretch of
// contour that one trial move re-optimises, and the lower bound that screens trial moves
// (docs/design.md#stage-3-keeps-each-regions-topology). Internal to stage 3.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "banded_qp.h"
#include "vec3.h"

namespace featreg::contour {

// ---- The box-constrained quadratic programme of one loop ----------------------------------------
//
// Point i is p_i = o_i + t_i d_i (o = outside vertex, d = inside - outside). Every term of I is
// |c + sum_j a_j t_j d_j|^2 over two (length) or three (curvature) consecutive points.
struct LoopQP {
    int n = 0;
    bool closed = true;
    std::vector<P3> o, d;
};

// I(C) of the loop for the t's t (Eq. 17-19).
double qp_energy(const LoopQP& q, const std::vector<double>& t);

// Scratch arrays of solve_qp, kept across loops so that a solve allocates nothing.
struct QPWork {
    BandedQP bands;
    BandedQPWork banded;
};

// Exact minimiser of the loop's I over [0, 1]^n (banded_qp.h: an active-set method on banded
// solves; the ridge there changes I by less than 1e-9 relative). The method starts from t = 0.5
// with no bound active, or with `warm` from the given t's, the bounds they touch active (the same
// minimiser, in fewer steps when the t's are close to it).
void solve_qp(const LoopQP& q, std::vector<double>& t, QPWork& w, bool warm = false);
// The same, with scratch arrays of its own.
void solve_qp(const LoopQP& q, std::vector<double>& t);

// ---- The live contour of the greedy moves -------------------------------------------------------
//
// During the greedy moves the contour is kept as one array of points per loop, in the order of the
// loop, so that a trial move reads a short contiguous stretch of memory. Moving a simple vertex v
// (BoundaryOptimiser in smooth_regions.cpp) changes one piece of one loop: the points on the
// spokes of v between the two edges of v's link that the contour crosses, which stay. A trial
// move copies the piece and `window + 2` points on either side into a LocalContour, evaluates the
// energies there, and writes back only when the move is kept.

struct Point {
    int edge, in, out;  // the candidate edge, its inside and its outside vertex
    double t;
    P3 o, d;  // the outside vertex and inside - outside (scaled coordinates)
    P3 pos() const { return o + t * d; }
};

struct Loop {
    std::vector<Point> pts;
    bool closed = true;
    bool changed = true;  // since its t's were last optimised
    double internal = 0;  // its I(C) after that optimisation
    int succ(int i) const { return i + 1 < static_cast<int>(pts.size()) ? i + 1 : (closed ? 0 : -1); }
    int pred(int i) const { return i > 0 ? i - 1 : (closed ? static_cast<int>(pts.size()) - 1 : -1); }
    // Squared length term of point i and its successor; curvature term centred at i (Eq. 18-19).
    double l_term(int i) const
    {
        const int s = succ(i);
        if (s < 0) return 0;
        const P3 r = pts[i].pos() - pts[s].pos();
        return dot(r, r);
    }
    double k_term(int i) const
    {
        const int s = succ(i), p = pred(i);
        if (s < 0 || p < 0) return 0;
        const P3 r = pts[s].pos() - 2.0 * pts[i].pos() + pts[p].pos();
        return dot(r, r);
    }
};

// The quadratic programme of the loop's t's.
LoopQP loop_qp(const Loop& loop);

// A stretch of contour for one trial move: its points with links between them (-1 where the chain
// or the stretch ends), the set of points whose t's are re-optimised (`items`, in the order in
// which they are relaxed) and the terms of I that involve them.
struct LocalContour {
    struct LP {
        P3 pos, o, d;
        double t;
        int pred, succ;
        int src;      // position in the loop; -1 - k for the point that the move creates on spoke k
        int in, out;  // its vertices
    };
    std::vector<LP> p;
    std::vector<int> items;
    std::vector<unsigned> in_set;

    unsigned stamp = 0;

    void set_t(int i, double value)
    {
        p[i].t = value;
        p[i].pos = p[i].o + value * p[i].d;
    }
    void link(bool cyclic)
    {
        const int n = static_cast<int>(p.size());
        for (int i = 0; i < n; ++i) {
            p[i].pred = i > 0 ? i - 1 : (cyclic ? n - 1 : -1);
            p[i].succ = i + 1 < n ? i + 1 : (cyclic ? 0 : -1);
        }
        if (in_set.size() < p.size()) in_set.resize(p.size(), 0);
    }
    bool contains(int i) const { return i >= 0 && in_set[i] == stamp; }
    void insert(int i)
    {
        if (i < 0 || in_set[i] == stamp) return;
        in_set[i] = stamp;
        items.push_back(i);
    }
    // The points of `core` (in order) and `window` points on either side of the pieces they form.
    void select(const int* core, int ncore, int window)
    {
        ++stamp;
        items.clear();
        for (int k = 0; k < ncore; ++k) insert(core[k]);
        const size_t n = items.size();
        for (size_t k = 0; k < n; ++k) {
            const int e = items[k];
            if (p[e].pred >= 0 && !contains(p[e].pred))
                for (int a = p[e].pred, w = 0; a >= 0 && w < window; a = p[a].pred, ++w) insert(a);
            if (p[e].succ >= 0 && !contains(p[e].succ))
                for (int b = p[e].succ, w = 0; b >= 0 && w < window; b = p[b].succ, ++w) insert(b);
        }
    }
    double l_term(int i) const
    {
        const int s = p[i].succ;
        if (s < 0) return 0;
        const P3 r = p[i].pos - p[s].pos;
        return dot(r, r);
    }
    double k_term(int i) const
    {
        const int s = p[i].succ, q = p[i].pred;
        if (s < 0 || q < 0) return 0;
        const P3 r = p[s].pos - 2.0 * p[i].pos + p[q].pos;
        return dot(r, r);
    }
    // The terms of I that involve at least one selected point. (The stretch holds two points
    // beyond the selected ones wherever the chain goes on, so every such term is complete.)
    double energy() const
    {
        double s = 0;
        for (int e = 0; e < static_cast<int>(p.size()); ++e) {
            // l(e) couples e and succ(e); kappa(e) couples pred(e), e, succ(e).
            const bool l = contains(e) || contains(p[e].succ);
            if (l) s += l_term(e);
            if (l || contains(p[e].pred)) s += k_term(e);
        }
        return s;
    }
    // Projected Gauss-Seidel on the t's of the selected points, the others fixed. Each term
    // involving t_e is r = r0 + w t_e d (d = inside - outside of e), so the best t_e is
    // t_e - (sum_w w r) . d / (sum_w w^2 |d|^2), clamped to [0, 1].
    void relax(int sweeps)
    {
        for (int s = 0; s < sweeps; ++s)
            for (int pass = 0; pass < 2; ++pass)
                for (size_t k = 0; k < items.size(); ++k) {
                    const int e = items[pass == 0 ? k : items.size() - 1 - k];
                    const P3 d = p[e].d;
                    const double dd = dot(d, d);
                    if (dd <= 0) continue;
                    const int q = p[e].pred, n = p[e].succ;
                    const P3 pe = p[e].pos;
                    P3 S;
                    double w2 = 0;
                    if (n >= 0) {  // l(e), w = 1
                        S = S + (pe - p[n].pos);
                        w2 += 1;
                        if (p[n].succ >= 0) {  // kappa(succ e), w = 1
                            S = S + (p[p[n].succ].pos - 2.0 * p[n].pos + pe);
                            w2 += 1;
                        }
                    }
                    if (q >= 0) {  // l(pred e), w = -1
                        S = S + (pe - p[q].pos);
                        w2 += 1;
                        if (p[q].pred >= 0) {  // kappa(pred e), w = 1
                            S = S + (pe - 2.0 * p[q].pos + p[p[q].pred].pos);
                            w2 += 1;
                        }
                        if (n >= 0) {  // kappa(e), w = -2
                            S = S - 2.0 * (p[n].pos - 2.0 * pe + p[q].pos);
                            w2 += 4;
                        }
                    }
                    if (w2 > 0) set_t(e, std::clamp(p[e].t - dot(S, d) / (w2 * dd), 0.0, 1.0));
                }
    }
};

// The terms of I that involve a point of [lo, hi] on a stretch of n points p that is not linked
// beyond its ends (the stretch holds two points beyond [lo, hi] wherever the chain goes on).
double stretch_energy(const P3* p, int n, int lo, int hi);

// A lower bound of stretch_energy over all t's of the points [lo, hi] (d: inside - outside of
// each point), given its value e at the current t's: the minimum of that quadratic without the
// box [0, 1], e - g H^-1 g / 2 with the gradient g and the Hessian H, which is pentadiagonal
// along the stretch. -infinity where a pivot of H is not clearly positive.
struct BoundScratch {
    std::vector<Band> h;
    std::vector<double> g, y;
    PentadiagonalLDLT ldlt;
};
double stretch_bound(const P3* p, const P3* d, int n, int lo, int hi, double e, BoundScratch& w);

}  // namespace featreg::contour
