#include "banded_qp.h"

#include <algorithm>

namespace featreg {

bool factor_pentadiagonal(const Band* m, int n, PentadiagonalLDLT& f, double min_pivot)
{
    f.D.resize(n);
    f.e1.resize(n);
    f.e2.resize(n);
    double* D = f.D.data();
    double* e1 = f.e1.data();
    double* e2 = f.e2.data();
    for (int i = 0; i < n; ++i) {
        e2[i] = i >= 2 ? m[i - 2][2] / D[i - 2] : 0.0;
        e1[i] = i >= 1 ? (m[i - 1][1] - (i >= 2 ? e2[i] * e1[i - 1] * D[i - 2] : 0.0)) / D[i - 1] : 0.0;
        D[i] = m[i][0] - (i >= 2 ? e2[i] * e2[i] * D[i - 2] : 0.0) - (i >= 1 ? e1[i] * e1[i] * D[i - 1] : 0.0);
        if (min_pivot > 0 && !(D[i] > min_pivot * m[i][0])) return false;
    }
    return true;
}

void solve_factored(const PentadiagonalLDLT& f, int n, double* x)
{
    const double* D = f.D.data();
    const double* e1 = f.e1.data();
    const double* e2 = f.e2.data();
    for (int i = 0; i < n; ++i) x[i] -= (i >= 1 ? e1[i] * x[i - 1] : 0.0) + (i >= 2 ? e2[i] * x[i - 2] : 0.0);
    for (int i = 0; i < n; ++i) x[i] /= D[i];
    for (int i = n - 1; i >= 0; --i)
        x[i] -= (i + 1 < n ? e1[i + 1] * x[i + 1] : 0.0) + (i + 2 < n ? e2[i + 2] * x[i + 2] : 0.0);
}

void solve_pentadiagonal(const Band* m, int n, double* x, PentadiagonalLDLT& f)
{
    factor_pentadiagonal(m, n, f);
    solve_factored(f, n, x);
}

void solve_cyclic_pentadiagonal(const Band* m, int n, double* x, BandedQPWork& w)
{
    const int k = n - 2;
    w.A.resize(k);
    for (int i = 0; i < k; ++i) w.A[i] = {m[i][0], i + 1 < k ? m[i][1] : 0.0, i + 2 < k ? m[i][2] : 0.0};
    // Columns of the coupling B between the first k variables and the last two.
    std::vector<double>&c0 = w.c0, &c1 = w.c1, &X0 = w.X0, &X1 = w.X1, &y = w.z;
    c0.assign(k, 0.0);
    c1.assign(k, 0.0);
    c0[k - 2] = m[k - 2][2];  // (n-4, n-2)
    c0[k - 1] = m[k - 1][1];  // (n-3, n-2)
    c1[k - 1] = m[k - 1][2];  // (n-3, n-1)
    c0[0] += m[n - 2][2];     // (n-2, 0)
    c1[0] += m[n - 1][1];     // (n-1, 0)
    c1[1] += m[n - 1][2];     // (n-1, 1)
    y.assign(x, x + k);
    X0 = c0;
    X1 = c1;
    factor_pentadiagonal(w.A.data(), k, w.ldlt);
    solve_factored(w.ldlt, k, y.data());
    solve_factored(w.ldlt, k, X0.data());
    solve_factored(w.ldlt, k, X1.data());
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

namespace {

// The system of one group of free variables (w.fr, in order) with the fixed ones moved to the
// right-hand side: its rows into w.M, the right-hand side into w.r.
void free_group_system(const BandedQP& b, const std::vector<std::uint8_t>& is_free, const std::vector<double>& x,
                       bool closed_group, BandedQPWork& w)
{
    const int n = b.n, m = static_cast<int>(w.fr.size());
    const std::vector<int>& fr = w.fr;
    w.M.resize(m);
    w.r.resize(m);
    Band* M = w.M.data();
    double* r = w.r.data();
    for (int a = 0; a < m; ++a) {
        const int i = fr[a];
        M[a] = {b.at(i, i), 0.0, 0.0};
        for (int k = 1; k <= 2; ++k)
            if (a + k < m || (closed_group && m >= 5)) M[a][k] = b.at(i, fr[a + k < m ? a + k : a + k - m]);
        r[a] = -b.g[i];
        for (int k = -2; k <= 2; ++k) {  // fixed neighbours move to the right-hand side
            int j = i + k;
            if (b.cyclic)
                j = j < 0 ? j + n : (j >= n ? j - n : j);
            else if (j < 0 || j >= n)
                continue;
            if (k != 0 && !is_free[j]) r[a] -= b.at(i, j) * x[j];
        }
    }
}

// Solves the system of one group of free variables (w.fr), writes them into x and empties w.fr.
void solve_free_group(const BandedQP& b, const std::vector<std::uint8_t>& is_free, std::vector<double>& x,
                      bool closed_group, BandedQPWork& w)
{
    const std::vector<int>& fr = w.fr;
    const int m = static_cast<int>(fr.size());
    if (m == 0) return;
    free_group_system(b, is_free, x, closed_group, w);
    double* r = w.r.data();
    if (closed_group && m >= 5) {
        solve_cyclic_pentadiagonal(w.M.data(), m, r, w);
    } else if (closed_group) {  // a handful of free variables around a cycle: dense
        Eigen::MatrixXd D = Eigen::MatrixXd::Zero(m, m);
        Eigen::VectorXd rr(m);
        for (int a = 0; a < m; ++a) {
            rr[a] = r[a];
            for (int c2 = 0; c2 < m; ++c2) D(a, c2) = b.at(fr[a], fr[c2]);
        }
        const Eigen::VectorXd y = D.ldlt().solve(rr);
        for (int a = 0; a < m; ++a) r[a] = y[a];
    } else {
        solve_pentadiagonal(w.M.data(), m, r, w.ldlt);
    }
    for (int a = 0; a < m; ++a) x[fr[a]] = r[a];
    w.fr.clear();
}

}  // namespace

void solve_free_variables(const BandedQP& b, const std::vector<std::uint8_t>& is_free, std::vector<double>& x,
                          BandedQPWork& w)
{
    const int n = b.n;
    std::vector<int>& fr = w.fr;
    fr.clear();
    int start = 0;
    if (b.cyclic) {  // start the walk just after a gap of two fixed variables, if there is one
        for (int i = 0; i < n; ++i)
            if (!is_free[i] && !is_free[i + 1 < n ? i + 1 : 0]) {
                start = i + 2 < n ? i + 2 : i + 2 - n;
                break;
            }
    }
    bool cyclic = b.cyclic;
    for (int i = 0; i < n && cyclic; ++i) cyclic = is_free[i] || is_free[i + 1 < n ? i + 1 : 0];
    int gap = 0;
    for (int s = 0, i = start; s < n; ++s, i = i + 1 < n ? i + 1 : 0) {
        if (is_free[i]) {
            fr.push_back(i);
            gap = 0;
        } else if (++gap == 2) {
            solve_free_group(b, is_free, x, false, w);
        }
    }
    solve_free_group(b, is_free, x, cyclic, w);
}

namespace {

// (H x + g)_i of a banded problem, n >= 5.
double banded_gradient(const BandedQP& b, const std::vector<double>& x, int i)
{
    const int n = b.n;
    double r = b.g[i];
    if (b.cyclic) {
        const int a2 = i >= 2 ? i - 2 : i - 2 + n, a1 = i >= 1 ? i - 1 : n - 1;
        const int c1 = i + 1 < n ? i + 1 : i + 1 - n, c2 = i + 2 < n ? i + 2 : i + 2 - n;
        r += b.h[a2][2] * x[a2];
        r += b.h[a1][1] * x[a1];
        r += b.h[i][0] * x[i];
        r += b.h[i][1] * x[c1];
        r += b.h[i][2] * x[c2];
    } else {
        if (i >= 2) r += b.h[i - 2][2] * x[i - 2];
        if (i >= 1) r += b.h[i - 1][1] * x[i - 1];
        r += b.h[i][0] * x[i];
        if (i + 1 < n) r += b.h[i][1] * x[i + 1];
        if (i + 2 < n) r += b.h[i][2] * x[i + 2];
    }
    return r;
}

enum : std::uint8_t { Free, Lower, Upper };

// One step of the active-set method from the feasible point w.x: solves for the free variables,
// steps towards that solution as far as the box allows and fixes the variable that blocks the
// step (returns true), or, when none blocks, releases the bound variable with the most wrong
// multiplier (returns true) or finds none (returns false: w.x is the minimiser).
bool active_set_step(const BandedQP& b, double release_tolerance, BandedQPWork& w)
{
    const int n = b.n;
    std::vector<std::uint8_t>&state = w.state, &is_free = w.is_free;
    std::vector<double>&x = w.x, &y = w.y;
    for (int i = 0; i < n; ++i) {
        is_free[i] = state[i] == Free;
        if (!is_free[i]) x[i] = state[i] == Lower ? 0.0 : 1.0;
    }
    y = x;
    solve_free_variables(b, is_free, y, w);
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
        return true;
    }
    int release = -1;
    double worst = release_tolerance;
    for (int i = 0; i < n; ++i) {
        if (state[i] == Free) continue;
        const double gi = banded_gradient(b, x, i);
        const double wrong = state[i] == Lower ? -gi : gi;
        if (wrong > worst) {
            worst = wrong;
            release = i;
        }
    }
    if (release < 0) return false;
    state[release] = Free;
    return true;
}

}  // namespace

void solve_banded_box_qp(const BandedQP& qp, std::vector<double>& t, BandedQPWork& w, bool warm)
{
    const int n = qp.n;
    BandedQP& b = w.ridged;
    b = qp;
    double mean_diag = 0;
    for (int i = 0; i < n; ++i) mean_diag += b.h[i][0];
    mean_diag = std::max(mean_diag / n, 1e-300);
    const double ridge = 1e-10 * mean_diag;
    for (int i = 0; i < n; ++i) {
        b.h[i][0] += ridge;
        b.g[i] -= ridge * 0.5;
    }
    w.state.assign(n, Free);
    w.is_free.assign(n, 1);
    w.x.assign(n, 0.5);
    w.y.resize(n);
    if (warm)
        for (int i = 0; i < n; ++i) {
            w.x[i] = std::clamp(t[i], 0.0, 1.0);
            if (w.x[i] == 0.0) w.state[i] = Lower;
            if (w.x[i] == 1.0) w.state[i] = Upper;
        }
    for (int iteration = 0; iteration < 4 * n + 20; ++iteration)
        if (!active_set_step(b, 1e-14 * mean_diag, w)) break;
    t = w.x;
    // Projected Gauss-Seidel polish.
    for (int sweep = 0; sweep < 3; ++sweep)
        for (int i = 0; i < n; ++i) {
            const double diag = b.h[i][0];
            if (diag > 0) t[i] = std::clamp(t[i] - banded_gradient(b, t, i) / diag, 0.0, 1.0);
        }
}

void solve_dense_box_qp(Eigen::MatrixXd H, const Eigen::VectorXd& g,
                        const std::function<double(const std::vector<double>&)>& objective, std::vector<double>& t)
{
    const int n = static_cast<int>(H.rows());
    H.diagonal().array() += 1e-10 * std::max(H.diagonal().mean(), 1e-300);
    int patterns = 1;
    for (int i = 0; i < n; ++i) patterns *= 3;
    std::vector<double> best(n, 0.5), x(n);
    double best_e = objective(best);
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
        const double e = objective(x);
        if (e < best_e) {
            best_e = e;
            best = x;
        }
    }
    t = best;
}

}  // namespace featreg
