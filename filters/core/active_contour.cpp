#include "active_contour.h"

#include <Eigen/Dense>

#include <limits>

namespace featreg::contour {

namespace {

template <class F>
void for_each_term(const LoopQP& q, F&& f)
{
    const int n = q.n;
    const int nl = q.closed ? n : n - 1;
    for (int i = 0; i < nl; ++i) {  // l_i = p_i - p_{i+1}
        const int a[2] = {i, i + 1 < n ? i + 1 : 0};
        const double w[2] = {1.0, -1.0};
        f(2, a, w);
    }
    const int k0 = q.closed ? 0 : 1, k1 = q.closed ? n : n - 1;
    if (n >= 3)
        for (int i = k0; i < k1; ++i) {  // kappa_i = p_{i+1} - 2 p_i + p_{i-1}
            const int a[3] = {i > 0 ? i - 1 : n - 1, i, i + 1 < n ? i + 1 : 0};
            const double w[3] = {1.0, -2.0, 1.0};
            f(3, a, w);
        }
}

// The coefficients of I(t) = const + g^T t + 1/2 t^T H t, term by term: add_g(i, value) for g
// and add_h(i, j, value) for H (every ordered pair of the term's points).
template <class G, class H>
void for_each_coefficient(const LoopQP& q, G&& add_g, H&& add_h)
{
    for_each_term(q, [&](int m, const int* a, const double* w) {
        P3 c;
        for (int k = 0; k < m; ++k) c = c + w[k] * q.o[a[k]];
        for (int i = 0; i < m; ++i) {
            add_g(a[i], 2 * w[i] * dot(c, q.d[a[i]]));
            for (int j = 0; j < m; ++j) add_h(a[i], a[j], 2 * w[i] * w[j] * dot(q.d[a[i]], q.d[a[j]]));
        }
    });
}

// The Hessian and linear term of a loop's I in band form (banded_qp.h; closed loops are cyclic).
void loop_bands(const LoopQP& q, BandedQP& b)
{
    b.n = q.n;
    b.cyclic = q.closed;
    b.h.assign(q.n, {0.0, 0.0, 0.0});
    b.g.assign(q.n, 0.0);
    for_each_coefficient(
        q, [&](int i, double v) { b.g[i] += v; },
        [&](int i, int j, double v) {
            // Store H(i, j) at the row from which j is 0..2 steps ahead (n >= 5: once).
            int k = j - i;
            if (q.closed && k < 0) k += q.n;
            if (k >= 0 && k <= 2) b.h[i][k] += v;
        });
}

// Loops of fewer than five points: the dense Hessian, and every face of the box (at most 3^4
// sign patterns) ranked by the loop's I.
void solve_qp_dense(const LoopQP& q, std::vector<double>& t)
{
    const int n = q.n;
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    for_each_coefficient(
        q, [&](int i, double v) { g[i] += v; }, [&](int i, int j, double v) { H(i, j) += v; });
    solve_dense_box_qp(
        std::move(H), g, [&](const std::vector<double>& x) { return qp_energy(q, x); }, t);
}

}  // namespace

double qp_energy(const LoopQP& q, const std::vector<double>& t)
{
    double e = 0;
    for_each_term(q, [&](int m, const int* a, const double* w) {
        P3 r;
        for (int k = 0; k < m; ++k) r = r + w[k] * (q.o[a[k]] + t[a[k]] * q.d[a[k]]);
        e += dot(r, r);
    });
    return e;
}

void solve_qp(const LoopQP& q, std::vector<double>& t, QPWork& w, bool warm)
{
    if (q.n == 0) return;
    if (q.n < 5) {  // the band form needs n >= 5 (each pair of points at most once within 2 steps)
        solve_qp_dense(q, t);
        return;
    }
    loop_bands(q, w.bands);
    solve_banded_box_qp(w.bands, t, w.banded, warm);
}

void solve_qp(const LoopQP& q, std::vector<double>& t)
{
    QPWork w;
    solve_qp(q, t, w);
}

LoopQP loop_qp(const Loop& loop)
{
    LoopQP q;
    q.n = static_cast<int>(loop.pts.size());
    q.closed = loop.closed;
    q.o.reserve(q.n);
    q.d.reserve(q.n);
    for (const Point& p : loop.pts) {
        q.o.push_back(p.o);
        q.d.push_back(p.d);
    }
    return q;
}

double stretch_energy(const P3* p, int n, int lo, int hi)
{
    double s = 0;
    for (int j = std::max(lo - 1, 0); j <= std::min(hi, n - 2); ++j) {
        const P3 r = p[j] - p[j + 1];
        s += dot(r, r);
    }
    for (int j = std::max(lo - 1, 1); j <= std::min(hi + 1, n - 2); ++j) {
        const P3 r = p[j + 1] - 2.0 * p[j] + p[j - 1];
        s += dot(r, r);
    }
    return s;
}

double stretch_bound(const P3* p, const P3* d, int n, int lo, int hi, double e, BoundScratch& w)
{
    constexpr double none = -std::numeric_limits<double>::infinity();
    const int m = hi - lo + 1;
    if (m <= 0) return e;
    w.h.resize(m);
    w.g.resize(m);
    for (int i = 0; i < m; ++i) {
        const int a = lo + i;
        const bool q = a > 0, nx = a + 1 < n, qq = a > 1, nn = a + 2 < n;
        const P3 pa = p[a];
        P3 S;  // the terms r with t_a in them, weighted by their coefficient w of t_a d_a
        double w2 = 0;
        if (nx) {  // l(a), w = 1
            S = S + (pa - p[a + 1]);
            w2 += 1;
            if (nn) {  // kappa(a + 1), w = 1
                S = S + (p[a + 2] - 2.0 * p[a + 1] + pa);
                w2 += 1;
            }
        }
        if (q) {  // l(a - 1), w = -1
            S = S + (pa - p[a - 1]);
            w2 += 1;
            if (qq) {  // kappa(a - 1), w = 1
                S = S + (pa - 2.0 * p[a - 1] + p[a - 2]);
                w2 += 1;
            }
            if (nx) {  // kappa(a), w = -2
                S = S - 2.0 * (p[a + 1] - 2.0 * pa + p[a - 1]);
                w2 += 4;
            }
        }
        w.g[i] = 2 * dot(S, d[a]);
        w.h[i] = {2 * w2 * dot(d[a], d[a]), 0.0, 0.0};
        // H(a, a+1): l(a) -1, kappa(a) -2, kappa(a+1) -2; H(a, a+2): kappa(a+1) 1.
        if (i + 1 < m) w.h[i][1] = 2 * (-1.0 - (q ? 2.0 : 0.0) - (nn ? 2.0 : 0.0)) * dot(d[a], d[a + 1]);
        if (i + 2 < m) w.h[i][2] = 2 * dot(d[a], d[a + 2]);
    }
    if (!factor_pentadiagonal(w.h.data(), m, w.ldlt, 1e-9)) return none;
    std::vector<double>& y = w.y;
    y = w.g;
    solve_factored(w.ldlt, m, y.data());
    double gy = 0;
    for (int i = 0; i < m; ++i) gy += w.g[i] * y[i];
    return e - 0.5 * gy;
}

}  // namespace featreg::contour
