#include "smooth_regions.h"

#include <Eigen/Dense>

#include <array>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "mesh_checks.h"
#include "mesh_geometry.h"
#include "vec3.h"

namespace featreg {
namespace {

// E is measured in units of kAreaUnit mean vertex areas (and I in mean edge lengths squared).
// The paper gives no units; with one vertex area per unit, Table 2's alpha = 0.15-0.25 would
// never remove a one-vertex spike of a boundary (that lowers I by at most about 1.5 after the
// t-optimisation), while the paper's figures show such spikes smoothed away. With 4, those alphas
// remove the worst spikes and notches: the squared turning angles of a jagged disc drop 7-8x and
// the region stays within 1% of its area (tests/test_stage3_smooth_regions.py), and on the
// registry meshes, whose regions are often one to three vertices wide, 10-15% of the raw
// region's vertices change; 8 smooths more (a disc with stronger noise also drops 7-8x) but
// reshapes thin regions: 25-30% of their vertices change and V-shaped regions become blobs.
constexpr double kAreaUnit = 4.0;


// ---- The box-constrained quadratic programme of one loop ----------------------------------------
//
// Point i is p_i = o_i + t_i d_i (o = outside vertex, d = inside - outside). Every term of I is
// |c + sum_j a_j t_j d_j|^2 over two (length) or three (curvature) consecutive points.
struct LoopQP {
    int n = 0;
    bool closed = true;
    std::vector<P3> o, d;
};

template <class F>
void for_each_term(const LoopQP& q, F&& f)
{
    const int n = q.n;
    auto idx = [&](int i) { return ((i % n) + n) % n; };
    const int nl = q.closed ? n : n - 1;
    for (int i = 0; i < nl; ++i) {  // l_i = p_i - p_{i+1}
        const int a[2] = {i, idx(i + 1)};
        const double w[2] = {1.0, -1.0};
        f(2, a, w);
    }
    const int k0 = q.closed ? 0 : 1, k1 = q.closed ? n : n - 1;
    if (n >= 3)
        for (int i = k0; i < k1; ++i) {  // kappa_i = p_{i+1} - 2 p_i + p_{i-1}
            const int a[3] = {idx(i - 1), i, idx(i + 1)};
            const double w[3] = {1.0, -2.0, 1.0};
            f(3, a, w);
        }
}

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

// The Hessian of a loop's I in band form: h[i][k] = H(i, i + k) for k = 0, 1, 2 (indices cyclic
// for a closed loop; only the upper half is stored, H is symmetric), and the linear term g.
struct Bands {
    int n = 0;
    bool closed = true;
    std::vector<std::array<double, 3>> h;
    std::vector<double> g;
    double at(int i, int j) const  // H(i, j) for cyclic distance <= 2
    {
        const int n_ = n;
        int k = j - i;
        if (closed) k = ((k % n_) + n_) % n_;
        if (k <= 2 && k >= 0 && (closed || i + k < n_)) return h[i][k];
        k = -k;
        if (closed) k = ((k % n_) + n_) % n_;
        const int base = closed ? ((j % n_) + n_) % n_ : j;
        if (k <= 2 && k >= 0) return h[base][k];
        return 0.0;
    }
};

Bands loop_bands(const LoopQP& q)
{
    Bands b;
    b.n = q.n;
    b.closed = q.closed;
    b.h.assign(q.n, {0.0, 0.0, 0.0});
    b.g.assign(q.n, 0.0);
    for_each_term(q, [&](int m, const int* a, const double* w) {
        P3 c;
        for (int k = 0; k < m; ++k) c = c + w[k] * q.o[a[k]];
        for (int i = 0; i < m; ++i) {
            b.g[a[i]] += 2 * w[i] * dot(c, q.d[a[i]]);
            for (int j = 0; j < m; ++j) {
                // Store H(a_i, a_j) at the row from which a_j is 0..2 steps ahead (n >= 5: once).
                int k = a[j] - a[i];
                if (q.closed) k = ((k % q.n) + q.n) % q.n;
                if (k >= 0 && k <= 2) b.h[a[i]][k] += 2 * w[i] * w[j] * dot(q.d[a[i]], q.d[a[j]]);
            }
        }
    });
    return b;
}

// Solves M x = r for a symmetric positive definite pentadiagonal M given by its bands
// (m[i] = {M(i,i), M(i,i+1), M(i,i+2)}): banded LDL^T, O(n).
void solve_pentadiagonal(const std::vector<std::array<double, 3>>& m, std::vector<double>& x)
{
    const int n = static_cast<int>(m.size());
    std::vector<double> D(n), e1(n, 0.0), e2(n, 0.0);
    for (int i = 0; i < n; ++i) {
        if (i >= 2) e2[i] = m[i - 2][2] / D[i - 2];
        if (i >= 1) e1[i] = (m[i - 1][1] - (i >= 2 ? e2[i] * e1[i - 1] * D[i - 2] : 0.0)) / D[i - 1];
        D[i] = m[i][0] - (i >= 2 ? e2[i] * e2[i] * D[i - 2] : 0.0) - (i >= 1 ? e1[i] * e1[i] * D[i - 1] : 0.0);
    }
    for (int i = 0; i < n; ++i) x[i] -= (i >= 1 ? e1[i] * x[i - 1] : 0.0) + (i >= 2 ? e2[i] * x[i - 2] : 0.0);
    for (int i = 0; i < n; ++i) x[i] /= D[i];
    for (int i = n - 1; i >= 0; --i)
        x[i] -= (i + 1 < n ? e1[i + 1] * x[i + 1] : 0.0) + (i + 2 < n ? e2[i + 2] * x[i + 2] : 0.0);
}

// Solves M x = r for a symmetric positive definite cyclic pentadiagonal M (bands as above, with
// M(i, i+k) = m[i][k] and indices mod n, n >= 5): the last two variables are eliminated by their
// Schur complement, which leaves an ordinary pentadiagonal system for the others.
void solve_cyclic_pentadiagonal(const std::vector<std::array<double, 3>>& m, std::vector<double>& x)
{
    const int n = static_cast<int>(m.size()), k = n - 2;
    std::vector<std::array<double, 3>> A(k);
    for (int i = 0; i < k; ++i) A[i] = {m[i][0], i + 1 < k ? m[i][1] : 0.0, i + 2 < k ? m[i][2] : 0.0};
    // Columns of the coupling B between the first k variables and the last two.
    std::vector<double> c0(k, 0.0), c1(k, 0.0);
    c0[k - 2] = m[k - 2][2];  // (n-4, n-2)
    c0[k - 1] = m[k - 1][1];  // (n-3, n-2)
    c1[k - 1] = m[k - 1][2];  // (n-3, n-1)
    c0[0] += m[n - 2][2];     // (n-2, 0)
    c1[0] += m[n - 1][1];     // (n-1, 0)
    c1[1] += m[n - 1][2];     // (n-1, 1)
    std::vector<double> y(x.begin(), x.begin() + k), X0 = c0, X1 = c1;
    solve_pentadiagonal(A, y);
    solve_pentadiagonal(A, X0);
    solve_pentadiagonal(A, X1);
    double S00 = m[n - 2][0], S01 = m[n - 2][1], S11 = m[n - 1][0], t0 = x[n - 2], t1 = x[n - 1];
    for (int i = 0; i < k; ++i) {
        S00 -= c0[i] * X0[i];
        S01 -= c0[i] * X1[i];
        S11 -= c1[i] * X1[i];
        t0 -= c0[i] * y[i];
        t1 -= c1[i] * y[i];
    }
    const double det = S00 * S11 - S01 * S01;
    const double z0 = (S11 * t0 - S01 * t1) / det, z1 = (S00 * t1 - S01 * t0) / det;
    for (int i = 0; i < k; ++i) x[i] = y[i] - X0[i] * z0 - X1[i] * z1;
    x[n - 2] = z0;
    x[n - 1] = z1;
}

// Solves H_FF x_F = -(g_F + H_FB x_B) for the free variables (is_free), writing x_F into x.
// In the order of the loop, the free variables restricted to H form pentadiagonal systems: the
// restriction only shortens distances. Two free variables are coupled when at most one bound
// variable lies between them, so the free variables split into independent groups at every gap of
// two or more bound variables; a closed loop without such a gap is one cyclic system.
void solve_free(const Bands& b, const std::vector<std::uint8_t>& is_free, std::vector<double>& x)
{
    const int n = b.n;
    std::vector<int> fr;
    int start = 0;
    if (b.closed) {  // start the walk just after a gap of two bound variables, if there is one
        for (int i = 0; i < n; ++i)
            if (!is_free[i] && !is_free[(i + 1) % n]) {
                start = (i + 2) % n;
                break;
            }
    }
    bool cyclic = b.closed;
    for (int i = 0; i < n && cyclic; ++i) cyclic = is_free[i] || is_free[(i + 1) % n];
    auto solve_group = [&](bool closed_group) {
        const int m = static_cast<int>(fr.size());
        if (m == 0) return;
        std::vector<std::array<double, 3>> M(m);
        std::vector<double> r(m);
        for (int a = 0; a < m; ++a) {
            const int i = fr[a];
            M[a] = {b.at(i, i), 0.0, 0.0};
            for (int k = 1; k <= 2; ++k)
                if (a + k < m || (closed_group && m >= 5)) M[a][k] = b.at(i, fr[(a + k) % m]);
            r[a] = -b.g[i];
            for (int k = -2; k <= 2; ++k) {  // bound neighbours move to the right-hand side
                int j = i + k;
                if (b.closed) j = ((j % n) + n) % n;
                else if (j < 0 || j >= n) continue;
                if (k != 0 && !is_free[j]) r[a] -= b.at(i, j) * x[j];
            }
        }
        if (closed_group && m >= 5) {
            solve_cyclic_pentadiagonal(M, r);
        } else if (closed_group) {  // a handful of free variables around a loop: dense
            Eigen::MatrixXd D = Eigen::MatrixXd::Zero(m, m);
            Eigen::VectorXd rr(m);
            for (int a = 0; a < m; ++a) {
                rr[a] = r[a];
                for (int c2 = 0; c2 < m; ++c2) D(a, c2) = b.at(fr[a], fr[c2]);
            }
            const Eigen::VectorXd y = D.ldlt().solve(rr);
            for (int a = 0; a < m; ++a) r[a] = y[a];
        } else {
            solve_pentadiagonal(M, r);
        }
        for (int a = 0; a < m; ++a) x[fr[a]] = r[a];
        fr.clear();
    };
    int gap = 0;
    for (int s = 0; s < n; ++s) {
        const int i = (start + s) % n;
        if (is_free[i]) {
            fr.push_back(i);
            gap = 0;
        } else if (++gap == 2) {
            solve_group(false);
        }
    }
    solve_group(cyclic);
}

// Loops of fewer than five points: enumerate the faces of the box (at most 3^4 sign patterns) and
// keep the best stationary point of each.
void solve_qp_dense(const LoopQP& q, std::vector<double>& t)
{
    const int n = q.n;
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    for_each_term(q, [&](int m, const int* a, const double* w) {
        P3 c;
        for (int k = 0; k < m; ++k) c = c + w[k] * q.o[a[k]];
        for (int i = 0; i < m; ++i) {
            g[a[i]] += 2 * w[i] * dot(c, q.d[a[i]]);
            for (int j = 0; j < m; ++j) H(a[i], a[j]) += 2 * w[i] * w[j] * dot(q.d[a[i]], q.d[a[j]]);
        }
    });
    H.diagonal().array() += 1e-10 * std::max(H.diagonal().mean(), 1e-300);
    int patterns = 1;
    for (int i = 0; i < n; ++i) patterns *= 3;
    std::vector<double> best(n, 0.5), x(n);
    double best_e = qp_energy(q, best);
    for (int p = 0; p < patterns; ++p) {
        std::vector<int> fr;
        int code = p;
        for (int i = 0; i < n; ++i, code /= 3) {
            const int s = code % 3;  // 0 free, 1 at 0, 2 at 1
            x[i] = s == 1 ? 0.0 : 1.0;
            if (s == 0) fr.push_back(i);
        }
        if (!fr.empty()) {
            Eigen::MatrixXd M(fr.size(), fr.size());
            Eigen::VectorXd r(fr.size());
            for (size_t a = 0; a < fr.size(); ++a) {
                r[a] = -g[fr[a]];
                for (int j = 0; j < n; ++j)
                    if (std::find(fr.begin(), fr.end(), j) == fr.end()) r[a] -= H(fr[a], j) * x[j];
                for (size_t b2 = 0; b2 < fr.size(); ++b2) M(a, b2) = H(fr[a], fr[b2]);
            }
            const Eigen::VectorXd y = M.ldlt().solve(r);
            bool inside_box = true;
            for (size_t a = 0; a < fr.size(); ++a) {
                inside_box &= y[a] >= 0 && y[a] <= 1;
                x[fr[a]] = y[a];
            }
            if (!inside_box) continue;
        }
        const double e = qp_energy(q, x);
        if (e < best_e) {
            best_e = e;
            best = x;
        }
    }
    t = best;
}

// Exact minimiser of the loop's I over [0, 1]^n: a primal active-set method whose equality
// subproblems are banded solves (solve_free), polished by projected Gauss-Seidel. A ridge of
// 1e-10 times the mean diagonal towards t = 0.5 makes the Hessian definite where I is flat in
// some direction; it changes I by less than 1e-9 relative.
void solve_qp(const LoopQP& q, std::vector<double>& t)
{
    const int n = q.n;
    if (n == 0) return;
    if (n < 5) {  // the band form needs n >= 5 (each pair of points at most once within 2 steps)
        solve_qp_dense(q, t);
        return;
    }
    Bands b = loop_bands(q);
    double mean_diag = 0;
    for (int i = 0; i < n; ++i) mean_diag += b.h[i][0];
    mean_diag = std::max(mean_diag / n, 1e-300);
    const double ridge = 1e-10 * mean_diag;
    for (int i = 0; i < n; ++i) {
        b.h[i][0] += ridge;
        b.g[i] -= ridge * 0.5;
    }
    auto grad = [&](const std::vector<double>& x, int i) {
        double r = b.g[i];
        for (int k = -2; k <= 2; ++k) {
            int j = i + k;
            if (b.closed) j = ((j % n) + n) % n;
            else if (j < 0 || j >= n) continue;
            if (k != 0 && j == i) continue;
            r += b.at(i, j) * x[j];
        }
        return r;
    };

    enum : std::uint8_t { Free, Lower, Upper };
    std::vector<std::uint8_t> state(n, Free), is_free(n, 1);
    std::vector<double> x(n, 0.5), y(n);
    for (int iteration = 0; iteration < 4 * n + 20; ++iteration) {
        for (int i = 0; i < n; ++i) {
            is_free[i] = state[i] == Free;
            if (!is_free[i]) x[i] = state[i] == Lower ? 0.0 : 1.0;
        }
        y = x;
        solve_free(b, is_free, y);
        // Step from the current (feasible) point towards y as far as the box allows, and fix the
        // variable that blocks the step.
        double step = 1.0;
        int blocking = -1;
        for (int i = 0; i < n; ++i) {
            if (!is_free[i]) continue;
            const double dir = y[i] - x[i];
            if (dir < 0 && x[i] + step * dir < 0) {
                step = x[i] / -dir;
                blocking = i;
            } else if (dir > 0 && x[i] + step * dir > 1) {
                step = (1 - x[i]) / dir;
                blocking = i;
            }
        }
        for (int i = 0; i < n; ++i)
            if (is_free[i]) x[i] = std::clamp(x[i] + step * (y[i] - x[i]), 0.0, 1.0);
        if (blocking >= 0) {
            state[blocking] = x[blocking] < 0.5 ? Lower : Upper;
            continue;
        }
        // All free variables optimal: release the bound variable with the most wrong multiplier.
        int release = -1;
        double worst = 1e-14 * mean_diag;
        for (int i = 0; i < n; ++i) {
            if (state[i] == Free) continue;
            const double gi = grad(x, i);
            const double wrong = state[i] == Lower ? -gi : gi;
            if (wrong > worst) {
                worst = wrong;
                release = i;
            }
        }
        if (release < 0) break;
        state[release] = Free;
    }
    t = x;
    // Projected Gauss-Seidel polish.
    for (int sweep = 0; sweep < 3; ++sweep)
        for (int i = 0; i < n; ++i) {
            const double diag = b.h[i][0];
            if (diag > 0) t[i] = std::clamp(t[i] - grad(t, i) / diag, 0.0, 1.0);
        }
}

LoopQP loop_qp(const std::vector<double>& V, const ContourLoop& loop)
{
    LoopQP q;
    q.n = static_cast<int>(loop.edges.size());
    q.closed = loop.closed;
    for (int i = 0; i < q.n; ++i) {
        q.o.push_back(at(V, loop.outside_vertex[i]));
        q.d.push_back(at(V, loop.inside_vertex[i]) - at(V, loop.outside_vertex[i]));
    }
    return q;
}

// ---- The contour as links between candidate edges ------------------------------------------------

struct Contour {
    const std::vector<double>& V;  // scaled coordinates
    const std::vector<int>& F;
    const EdgeTopology& topo;
    const std::vector<int>& face_edges;
    std::vector<std::uint8_t> inside;
    std::vector<int> succ, pred;  // per edge, -1 when not on the contour or at a chain end
    std::vector<double> t;        // per edge, the parameter of its point
    std::vector<P3> pos, dirv;    // per candidate edge: its point and inside - outside (caches)

    Contour(const std::vector<double>& V_, const std::vector<int>& F_, const EdgeTopology& topo_,
            const std::vector<int>& fe, std::vector<std::uint8_t> in)
        : V(V_), F(F_), topo(topo_), face_edges(fe), inside(std::move(in)),
          succ(topo_.num_edges(), -1), pred(topo_.num_edges(), -1), t(topo_.num_edges(), 0.5),
          pos(V_.empty() ? 0 : topo_.num_edges()), dirv(V_.empty() ? 0 : topo_.num_edges())
    {
        const int nf = static_cast<int>(F.size() / 3);
        for (int f = 0; f < nf; ++f) link_face(f);
        if (!V.empty())
            for (int e = 0; e < topo.num_edges(); ++e)
                if (candidate(e)) set_t(e, 0.5);
    }

    bool candidate(int e) const
    {
        return inside[topo.edge_vertices[2 * e]] != inside[topo.edge_vertices[2 * e + 1]];
    }
    int inner(int e) const { return inside[topo.edge_vertices[2 * e]] ? topo.edge_vertices[2 * e] : topo.edge_vertices[2 * e + 1]; }
    int outer(int e) const { return inside[topo.edge_vertices[2 * e]] ? topo.edge_vertices[2 * e + 1] : topo.edge_vertices[2 * e]; }
    const P3& point(int e) const { return pos[e]; }
    const P3& dir(int e) const { return dirv[e]; }
    // Sets the parameter of candidate edge e and refreshes its cached point and direction.
    void set_t(int e, double value)
    {
        t[e] = value;
        const P3 o = at(V, outer(e));
        dirv[e] = at(V, inner(e)) - o;
        pos[e] = o + value * dirv[e];
    }

    // In face f (corners counter-clockwise), the contour enters through the edge that goes from
    // outside to inside and leaves through the edge that goes from inside to outside.
    void face_link(int f, int& from, int& to) const
    {
        from = to = -1;
        for (int k = 0; k < 3; ++k) {
            const bool a = inside[F[3 * f + k]], b = inside[F[3 * f + (k + 1) % 3]];
            if (!a && b) from = face_edges[3 * f + k];
            if (a && !b) to = face_edges[3 * f + k];
        }
    }
    void link_face(int f)
    {
        int a, b;
        face_link(f, a, b);
        if (a >= 0 && b >= 0) {
            succ[a] = b;
            pred[b] = a;
        }
    }
    void unlink_face(int f)
    {
        int a, b;
        face_link(f, a, b);
        if (a >= 0 && b >= 0) {
            succ[a] = -1;
            pred[b] = -1;
        }
    }

    // Squared length term of the point e and its successor; curvature term centred at e.
    double l_term(int e) const
    {
        if (succ[e] < 0) return 0;
        const P3 r = point(e) - point(succ[e]);
        return dot(r, r);
    }
    double k_term(int e) const
    {
        if (succ[e] < 0 || pred[e] < 0) return 0;
        const P3 r = point(succ[e]) - 2.0 * point(e) + point(pred[e]);
        return dot(r, r);
    }
};

// Scratch sets of edges with O(1) membership, reused across trial moves.
struct EdgeSet {
    std::vector<int> stamp;
    std::vector<int> items;
    int current = 1;
    explicit EdgeSet(int ne) : stamp(ne, 0) {}
    void clear()
    {
        items.clear();
        ++current;
    }
    bool insert(int e)
    {
        if (e < 0 || stamp[e] == current) return false;
        stamp[e] = current;
        items.push_back(e);
        return true;
    }
    bool contains(int e) const { return e >= 0 && stamp[e] == current; }
};

// The terms of I that involve at least one edge of `set`.
double local_energy(const Contour& c, const EdgeSet& set, EdgeSet& terms)
{
    terms.clear();
    for (int e : set.items) {
        terms.insert(e);
        terms.insert(c.pred[e]);
        terms.insert(c.succ[e]);
        if (c.pred[e] >= 0) terms.insert(c.pred[c.pred[e]]);
    }
    double s = 0;
    for (int e : terms.items) {
        // l(e) couples e and succ(e); kappa(e) couples pred(e), e, succ(e).
        if (set.contains(e) || set.contains(c.succ[e])) s += c.l_term(e);
        if (set.contains(e) || set.contains(c.succ[e]) || set.contains(c.pred[e])) s += c.k_term(e);
    }
    return s;
}

// Projected Gauss-Seidel on the t's of `vars`, the other points fixed.
void relax(Contour& c, const std::vector<int>& vars, int sweeps)
{
    for (int s = 0; s < sweeps; ++s)
        for (int pass = 0; pass < 2; ++pass)
            for (size_t k = 0; k < vars.size(); ++k) {
                const int e = vars[pass == 0 ? k : vars.size() - 1 - k];
                const P3 d = c.dir(e);
                const double dd = dot(d, d);
                if (dd <= 0) continue;
                const int p = c.pred[e], n = c.succ[e];
                const int pp = p >= 0 ? c.pred[p] : -1, nn = n >= 0 ? c.succ[n] : -1;
                const double te = c.t[e];
                // Each term is r = r0 + w t_e d; minimise sum |r|^2 over t_e.
                double A = 0, B = 0;
                auto add = [&](P3 r, double w) {
                    const P3 r0 = r - (w * te) * d;
                    A += w * w * dd;
                    B += w * dot(r0, d);
                };
                const P3 pe = c.point(e);
                if (n >= 0) add(pe - c.point(n), 1.0);
                if (p >= 0) add(c.point(p) - pe, -1.0);
                if (p >= 0 && n >= 0) add(c.point(n) - 2.0 * pe + c.point(p), -2.0);
                if (p >= 0 && pp >= 0) add(pe - 2.0 * c.point(p) + c.point(pp), 1.0);
                if (n >= 0 && nn >= 0) add(c.point(nn) - 2.0 * c.point(n) + pe, 1.0);
                if (A > 0) c.set_t(e, std::clamp(-B / A, 0.0, 1.0));
            }
}

}  // namespace

namespace {

// The loops of a contour, each walked from the start of its chain (or from its first edge),
// with the current t's.
std::vector<ContourLoop> extract_loops(const Contour& c)
{
    std::vector<ContourLoop> loops;
    std::vector<std::uint8_t> seen(c.topo.num_edges(), 0);
    for (int e0 = 0; e0 < c.topo.num_edges(); ++e0) {
        if (seen[e0] || !c.candidate(e0)) continue;
        // Walk back to the start of an open chain (or once around a loop).
        int s = e0;
        while (c.pred[s] >= 0 && c.pred[s] != e0) s = c.pred[s];
        ContourLoop loop;
        loop.closed = c.pred[s] >= 0;  // the walk back ended at e0's successor: a closed loop
        for (int e = s; e >= 0 && !seen[e]; e = c.succ[e]) {
            seen[e] = 1;
            loop.edges.push_back(e);
            loop.inside_vertex.push_back(c.inner(e));
            loop.outside_vertex.push_back(c.outer(e));
            loop.t.push_back(c.t[e]);
        }
        loops.push_back(std::move(loop));
    }
    return loops;
}

}  // namespace

std::vector<ContourLoop> trace_contour(const std::vector<int>& F, const EdgeTopology& topo,
                                       const std::vector<std::uint8_t>& inside)
{
    static const std::vector<double> no_coordinates;
    const std::vector<int> fe = face_edge_table(topo, F);
    return extract_loops(Contour(no_coordinates, F, topo, fe, inside));
}

double internal_energy(const std::vector<double>& V, const ContourLoop& loop)
{
    return qp_energy(loop_qp(V, loop), loop.t);
}

double optimize_contour(const std::vector<double>& V, ContourLoop& loop)
{
    const LoopQP q = loop_qp(V, loop);
    solve_qp(q, loop.t);
    return qp_energy(q, loop.t);
}

SmoothRegions compute_smooth_regions(const std::vector<double>& V, const std::vector<int>& F,
                                     const EdgeTopology& topo, const std::vector<int>& raw_region,
                                     const SmoothRegionOptions& o, const Progress& progress)
{
    const int nv = static_cast<int>(V.size() / 3);
    if (!(o.alpha >= 0 && o.alpha <= 1)) throw InputError("alpha must be in [0, 1] (got " + std::to_string(o.alpha) + ").");
    if (o.max_rounds < 0) throw InputError("The round cap must be >= 0.");
    if (o.window < 0 || o.window > 64) throw InputError("The window must be in [0, 64].");
    if (static_cast<int>(raw_region.size()) != nv) throw InputError("There must be one region label per vertex.");
    int regions = 0;
    for (int r : raw_region) regions = std::max(regions, r + 1);

    // Scale-free units: lengths in mean edge lengths, areas in mean vertex areas.
    const double L = mean_edge_length(V, topo);
    std::vector<double> Vs(V.size());
    for (size_t i = 0; i < V.size(); ++i) Vs[i] = V[i] / L;
    std::vector<double> area = vertex_areas(V, F);
    double total = 0;
    int with_area = 0;
    for (double a : area) {
        total += a;
        with_area += a > 0;
    }
    const double area_unit = kAreaUnit * total / std::max(with_area, 1);
    for (double& a : area) a /= area_unit;

    std::vector<std::uint8_t> raw(nv);
    for (int v = 0; v < nv; ++v) raw[v] = raw_region[v] >= 0;
    const std::vector<int> fe = face_edge_table(topo, F);
    const VertexRings rings = build_vertex_rings(nv, F);
    Contour c(Vs, F, topo, fe, raw);
    // ring_edge[k]: the edge from the vertex to rings.ring[k], aligned with the rings.
    std::vector<int> ring_edge(rings.ring.size());
    for (int v = 0; v < nv; ++v)
        for (int k = rings.offsets[v]; k < rings.offsets[v + 1]; ++k) {
            // The edge (v, ring[k]) is an edge of the face after it, or of the one before it.
            int e = -1;
            for (int f : {rings.ring_face[k], k > rings.offsets[v] ? rings.ring_face[k - 1] : rings.ring_face[rings.offsets[v + 1] - 1]}) {
                for (int j = 0; j < 3 && f >= 0 && e < 0; ++j) {
                    const int x = topo.edge_vertices[2 * fe[3 * f + j]], y = topo.edge_vertices[2 * fe[3 * f + j] + 1];
                    if ((x == v && y == rings.ring[k]) || (y == v && x == rings.ring[k])) e = fe[3 * f + j];
                }
            }
            ring_edge[k] = e >= 0 ? e : topo.find_edge(v, rings.ring[k]);
        }

    SmoothRegions out;
    out.regions = regions;
    auto optimize_all = [&](double& internal) {
        internal = 0;
        std::vector<ContourLoop> loops = extract_loops(c);
        for (ContourLoop& loop : loops) {
            internal += optimize_contour(Vs, loop);
            for (size_t i = 0; i < loop.edges.size(); ++i) c.set_t(loop.edges[i], loop.t[i]);
        }
        return loops;
    };
    report(progress, 5, "Smooth regions: optimising the initial contour");
    optimize_all(out.internal_before);
    out.external_before = 0;
    out.energy_before = o.alpha * out.internal_before;

    // A vertex may move when it is an interior manifold vertex whose ring has exactly one run of
    // inside neighbours and one run of outside neighbours (removing or adding it keeps the topology).
    auto simple = [&](int v) {
        if (rings.kind[v] != VertexRings::Closed) return false;
        const int b = rings.offsets[v], d = rings.offsets[v + 1] - b;
        int changes = 0;
        for (int k = 0; k < d; ++k) changes += c.inside[rings.ring[b + k]] != c.inside[rings.ring[b + (k + 1) % d]];
        return changes == 2;
    };
    // The end of a strip one vertex wide and at least two long is kept: locally it is the same as
    // a one-vertex spike, and removing it would pay in the same way, so without this rule such
    // strips (the creases of CAD parts) would be eaten from their ends one vertex at a time.
    auto inside_neighbours = [&](int v, int& last) {
        int n = 0;
        for (int k = rings.offsets[v]; k < rings.offsets[v + 1]; ++k)
            if (c.inside[rings.ring[k]]) {
                ++n;
                last = rings.ring[k];
            }
        return n;
    };
    auto strip_end = [&](int v) {
        int u = -1, w = -1;
        return inside_neighbours(v, u) == 1 && inside_neighbours(u, w) <= 2;
    };
    // Local internal energy (Eq. 16): the terms of the contour points on the edges of v.
    auto local_internal = [&](int v) {
        double s = 0;
        for (int k = rings.offsets[v]; k < rings.offsets[v + 1]; ++k) {
            const int e = ring_edge[k];
            if (e >= 0 && c.candidate(e)) s += c.l_term(e) + c.k_term(e);
        }
        return s;
    };

    EdgeSet before(topo.num_edges()), after(topo.num_edges()), terms(topo.num_edges());
    std::vector<int> saved_edges;
    std::vector<double> saved_t;
    std::vector<int> vars;
    auto star_edges = [&](int v, EdgeSet& set) {
        // The candidate edges of the star of v (its spokes and the edges of its link) and
        // `window` points on either side of them along the contour.
        set.clear();
        for (int k = rings.offsets[v]; k < rings.offsets[v + 1]; ++k) {
            const int f = rings.ring_face[k];
            for (int j = 0; j < 3; ++j)
                if (c.candidate(fe[3 * f + j])) set.insert(fe[3 * f + j]);
        }
        // Walk outwards only from the ends of the piece of contour inside the star.
        const size_t core = set.items.size();
        for (size_t i = 0; i < core; ++i) {
            const int e = set.items[i];
            if (c.pred[e] >= 0 && !set.contains(c.pred[e]))
                for (int a = c.pred[e], w = 0; a >= 0 && w < o.window; a = c.pred[a], ++w) set.insert(a);
            if (c.succ[e] >= 0 && !set.contains(c.succ[e]))
                for (int b = c.succ[e], w = 0; b >= 0 && w < o.window; b = c.succ[b], ++w) set.insert(b);
        }
    };
    auto flip = [&](int v) {
        for (int k = rings.offsets[v]; k < rings.offsets[v + 1]; ++k) c.unlink_face(rings.ring_face[k]);
        c.inside[v] = !c.inside[v];
        for (int k = rings.offsets[v]; k < rings.offsets[v + 1]; ++k) c.link_face(rings.ring_face[k]);
        for (int k = rings.offsets[v]; k < rings.offsets[v + 1]; ++k) {
            const int e = ring_edge[k];
            if (c.candidate(e)) c.set_t(e, 0.5);
        }
    };
    // Tries moving v to the other side; keeps the move when J drops. Returns whether kept.
    std::vector<std::uint8_t> dirty(nv, 1), next_dirty(nv, 0);
    // The region of each inside vertex: a vertex that joins takes the region of its inside
    // neighbours (one run of them, so one region: moves never merge regions).
    std::vector<int> label(raw_region);
    auto try_move = [&](int v) {
        if (!simple(v) || (c.inside[v] && strip_end(v))) return false;
        star_edges(v, before);
        const double i_before = local_energy(c, before, terms);
        saved_edges = before.items;
        saved_t.clear();
        for (int e : saved_edges) saved_t.push_back(c.t[e]);
        flip(v);
        star_edges(v, after);
        vars = after.items;
        relax(c, vars, 2);
        const double i_after = local_energy(c, after, terms);
        const double de = (c.inside[v] == raw[v] ? -1.0 : 1.0) * area[v];
        const double dj = o.alpha * (i_after - i_before) + (1 - o.alpha) * de;
        if (dj < -1e-9) {  // a margin, so that rounding never decides a move
            if (c.inside[v]) {
                for (int k = rings.offsets[v]; k < rings.offsets[v + 1]; ++k)
                    if (c.inside[rings.ring[k]]) label[v] = label[rings.ring[k]];
            } else {
                label[v] = -1;
            }
            for (int e : after.items) next_dirty[topo.edge_vertices[2 * e]] = next_dirty[topo.edge_vertices[2 * e + 1]] = 1;
            return true;
        }
        flip(v);
        for (size_t i = 0; i < saved_edges.size(); ++i) c.set_t(saved_edges[i], saved_t[i]);
        return false;
    };

    std::vector<std::pair<double, int>> order;
    for (out.rounds = 0; out.rounds < o.max_rounds && o.alpha > 0; ++out.rounds) {
        int moved = 0;
        for (int pass = 0; pass < 2; ++pass) {  // (c) removals, then (d) additions
            order.clear();
            for (int v = 0; v < nv; ++v) {
                if (!dirty[v] || c.inside[v] != (pass == 0)) continue;
                bool boundary = false;
                for (int k = rings.offsets[v]; k < rings.offsets[v + 1] && !boundary; ++k)
                    boundary = c.inside[rings.ring[k]] != c.inside[v];
                if (boundary && simple(v)) order.emplace_back(pass == 0 ? -local_internal(v) : local_internal(v), v);
            }
            std::sort(order.begin(), order.end());
            for (const auto& [key, v] : order) {
                (void)key;
                if (c.inside[v] != (pass == 0)) continue;
                if (try_move(v)) {
                    ++moved;
                    ++(pass == 0 ? out.removed : out.added);
                }
            }
        }
        dirty.swap(next_dirty);
        std::fill(next_dirty.begin(), next_dirty.end(), 0);
        report(progress, 10 + std::min(80, 8 * out.rounds), "Smooth regions: moving the boundary");
        if (moved == 0) {
            out.converged = true;
            break;
        }
    }
    if (o.alpha == 0) out.converged = true;

    report(progress, 92, "Smooth regions: optimising the final contour");
    out.loops = optimize_all(out.internal_after);
    double ext = 0;
    for (int v = 0; v < nv; ++v) ext += c.inside[v] != raw[v] ? area[v] : 0.0;
    out.external_after = ext;
    out.energy_after = o.alpha * out.internal_after + (1 - o.alpha) * out.external_after;
    out.region = label;
    for (ContourLoop& loop : out.loops) loop.region = label[loop.inside_vertex.front()];
    report(progress, 100, "Smooth regions: done");
    return out;
}

}  // namespace featreg
