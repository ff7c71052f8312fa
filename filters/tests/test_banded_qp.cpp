#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "banded_qp.h"

using namespace featreg;

namespace {

// The problem of order n whose every row of H is `row` (g = 0).
BandedQP constant_band(int n, bool cyclic, const Band& row)
{
    BandedQP qp;
    qp.n = n;
    qp.cyclic = cyclic;
    qp.h.assign(n, row);
    qp.g.assign(n, 0.0);
    return qp;
}

// A random banded problem shaped like stage 3's: H = B^T B (+ shift I) with every row of B
// coupling three consecutive variables (mod n when cyclic), so that H is pentadiagonal and
// positive semidefinite; g uniform in [-scale, scale].
BandedQP random_problem(int n, bool cyclic, std::mt19937& rng, double shift = 0.0, double scale = 1.0)
{
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::MatrixXd H = shift * Eigen::MatrixXd::Identity(n, n);
    const int rows = cyclic ? n : n - 2;
    for (int r = 0; r < rows; ++r) {
        const int c[3] = {r, (r + 1) % n, (r + 2) % n};
        const double b[3] = {u(rng), u(rng), u(rng)};
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) H(c[i], c[j]) += b[i] * b[j];
    }
    BandedQP qp = constant_band(n, cyclic, {0.0, 0.0, 0.0});
    for (int i = 0; i < n; ++i) {
        for (int k = 0; k <= 2; ++k)
            if (cyclic || i + k < n) qp.h[i][k] = H(i, (i + k) % n);
        qp.g[i] = scale * u(rng);
    }
    return qp;
}

Eigen::MatrixXd dense(const BandedQP& qp)
{
    Eigen::MatrixXd H(qp.n, qp.n);
    for (int i = 0; i < qp.n; ++i)
        for (int j = 0; j < qp.n; ++j) H(i, j) = qp.at(i, j);
    return H;
}

double objective(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const std::vector<double>& x)
{
    const Eigen::VectorXd xv = Eigen::Map<const Eigen::VectorXd>(x.data(), g.size());
    return 0.5 * xv.dot(H * xv) + xv.dot(g);
}

Eigen::VectorXd g_of(const BandedQP& qp)
{
    return Eigen::Map<const Eigen::VectorXd>(qp.g.data(), qp.n);
}

double objective(const BandedQP& qp, const std::vector<double>& x)
{
    return objective(dense(qp), g_of(qp), x);
}

// The minimiser over [0, 1]^n by brute force: the stationary point of every face of the box
// (3^n of them), the lowest one inside the box.
std::vector<double> brute_force(const Eigen::MatrixXd& H, const Eigen::VectorXd& g)
{
    const int n = static_cast<int>(g.size());
    int faces = 1;
    for (int i = 0; i < n; ++i) faces *= 3;
    std::vector<double> best, x(n);
    double best_q = INFINITY;
    for (int p = 0; p < faces; ++p) {
        std::vector<int> fr;
        for (int i = 0, code = p; i < n; ++i, code /= 3) {
            x[i] = code % 3 == 2 ? 1.0 : 0.0;
            if (code % 3 == 0) fr.push_back(i);
        }
        const int m = static_cast<int>(fr.size());
        Eigen::MatrixXd M(m, m);
        Eigen::VectorXd r(m);
        for (int a = 0; a < m; ++a) {
            r[a] = -g[fr[a]];
            for (int j = 0; j < n; ++j)
                if (std::find(fr.begin(), fr.end(), j) == fr.end()) r[a] -= H(fr[a], j) * x[j];
            for (int b = 0; b < m; ++b) M(a, b) = H(fr[a], fr[b]);
        }
        const Eigen::VectorXd y = M.fullPivLu().solve(r);
        bool inside = true;
        for (int a = 0; a < m; ++a) {
            inside &= y[a] >= -1e-12 && y[a] <= 1 + 1e-12;
            x[fr[a]] = std::clamp(y[a], 0.0, 1.0);
        }
        if (inside && objective(H, g, x) < best_q) {
            best_q = objective(H, g, x);
            best = x;
        }
    }
    return best;
}

// The KKT conditions of the box: the gradient vanishes at free variables, points into the box at
// variables on a bound. tol: absolute, on the gradient.
void expect_kkt(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const std::vector<double>& x, double tol)
{
    const Eigen::VectorXd grad = H * Eigen::Map<const Eigen::VectorXd>(x.data(), g.size()) + g;
    for (int i = 0; i < static_cast<int>(g.size()); ++i) {
        ASSERT_GE(x[i], 0.0) << i;
        ASSERT_LE(x[i], 1.0) << i;
        if (x[i] == 0.0)
            EXPECT_GE(grad[i], -tol) << i;
        else if (x[i] == 1.0)
            EXPECT_LE(grad[i], tol) << i;
        else
            EXPECT_NEAR(grad[i], 0.0, tol) << i;
    }
}

double mean_diagonal(const BandedQP& qp)
{
    double s = 0;
    for (const Band& b : qp.h) s += b[0];
    return s / qp.n;
}

}  // namespace

TEST(BandedQP, PentadiagonalSolveMatchesDense)
{
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int n = 1; n <= 30; ++n) {
        const BandedQP qp = random_problem(n, false, rng, 0.5);
        std::vector<double> x(qp.g);
        PentadiagonalLDLT f;
        ASSERT_TRUE(factor_pentadiagonal(qp.h.data(), n, f, 1e-12));
        solve_factored(f, n, x.data());
        const Eigen::VectorXd expected = dense(qp).ldlt().solve(Eigen::Map<const Eigen::VectorXd>(qp.g.data(), n));
        for (int i = 0; i < n; ++i) EXPECT_NEAR(x[i], expected[i], 1e-9 * (1 + std::fabs(expected[i]))) << n;
        std::vector<double> y(qp.g);
        solve_pentadiagonal(qp.h.data(), n, y.data(), f);
        EXPECT_EQ(x, y);
    }
}

TEST(BandedQP, FactorisationRefusesAMatrixThatIsNotDefinite)
{
    // [[1, 2], [2, 1]] is indefinite: its second pivot is 1 - 4 = -3.
    const std::vector<Band> m = {{1.0, 2.0, 0.0}, {1.0, 0.0, 0.0}};
    PentadiagonalLDLT f;
    EXPECT_FALSE(factor_pentadiagonal(m.data(), 2, f, 1e-9));
    EXPECT_TRUE(factor_pentadiagonal(m.data(), 2, f));  // no pivot check: factors it anyway
    EXPECT_DOUBLE_EQ(f.D[1], -3.0);
    // Singular ([[1, 1], [1, 1]]): a zero pivot is not above the threshold either.
    const std::vector<Band> s = {{1.0, 1.0, 0.0}, {1.0, 0.0, 0.0}};
    EXPECT_FALSE(factor_pentadiagonal(s.data(), 2, f, 1e-9));
}

TEST(BandedQP, CyclicPentadiagonalSolveMatchesDense)
{
    std::mt19937 rng(2);
    BandedQPWork w;
    for (int n = 5; n <= 40; ++n) {
        const BandedQP qp = random_problem(n, true, rng, 0.5);
        std::vector<double> x(qp.g);
        solve_cyclic_pentadiagonal(qp.h.data(), n, x.data(), w);
        const Eigen::VectorXd expected = dense(qp).ldlt().solve(Eigen::Map<const Eigen::VectorXd>(qp.g.data(), n));
        for (int i = 0; i < n; ++i) EXPECT_NEAR(x[i], expected[i], 1e-9 * (1 + std::fabs(expected[i]))) << n;
    }
}

TEST(BandedQP, FreeVariableSolveMatchesDense)
{
    // Random free sets, and the patterns that exercise the grouping: all free, one free, every
    // other one free (single fixed gaps keep a cyclic problem one cyclic group), pairs of fixed
    // variables (independent groups), and a cyclic group of fewer than five free variables.
    std::mt19937 rng(3);
    std::bernoulli_distribution coin(0.6);
    BandedQPWork w;
    for (int trial = 0; trial < 400; ++trial) {
        const int n = 5 + trial % 23;
        const bool cyclic = trial % 2 == 1;
        const BandedQP qp = random_problem(n, cyclic, rng, 0.3);
        std::vector<std::uint8_t> is_free(n);
        const int pattern = (trial / 2) % 6;
        for (int i = 0; i < n; ++i)
            is_free[i] = pattern == 0   ? 1
                         : pattern == 1 ? i == n / 2
                         : pattern == 2 ? i % 2 == 0
                         : pattern == 3 ? i % 5 >= 2
                         : pattern == 4 ? i < 4
                                        : coin(rng);
        std::vector<double> x(n);
        for (int i = 0; i < n; ++i) x[i] = is_free[i] ? -7.0 : (i % 3 == 0 ? 1.0 : 0.0);
        const std::vector<double> fixed = x;
        solve_free_variables(qp, is_free, x, w);
        // Dense: H_FF x_F = -(g_F + H_FB x_B).
        std::vector<int> fr;
        for (int i = 0; i < n; ++i)
            if (is_free[i]) fr.push_back(i);
        const int m = static_cast<int>(fr.size());
        const Eigen::MatrixXd H = dense(qp);
        Eigen::MatrixXd M(m, m);
        Eigen::VectorXd r(m);
        for (int a = 0; a < m; ++a) {
            r[a] = -qp.g[fr[a]];
            for (int j = 0; j < n; ++j)
                if (!is_free[j]) r[a] -= H(fr[a], j) * fixed[j];
            for (int b = 0; b < m; ++b) M(a, b) = H(fr[a], fr[b]);
        }
        const Eigen::VectorXd y = M.ldlt().solve(r);
        for (int a = 0; a < m; ++a) EXPECT_NEAR(x[fr[a]], y[a], 1e-8 * (1 + std::fabs(y[a]))) << trial;
        for (int i = 0; i < n; ++i)
            if (!is_free[i]) EXPECT_EQ(x[i], fixed[i]) << trial;
    }
}

TEST(BandedQP, BoxQPMatchesBruteForce)
{
    std::mt19937 rng(4);
    BandedQPWork w;
    int on_bound = 0, inside = 0;  // minimisers with some variable on a bound / strictly inside
    for (int trial = 0; trial < 120; ++trial) {
        const int n = 5 + trial % 4;  // 3^8 faces at most
        const bool cyclic = trial % 2 == 0;
        const BandedQP qp = random_problem(n, cyclic, rng, 0.05, 1.5);
        std::vector<double> x;
        solve_banded_box_qp(qp, x, w);
        const std::vector<double> expected = brute_force(dense(qp), g_of(qp));
        ASSERT_EQ(x.size(), expected.size());
        const double q = objective(qp, x), q_best = objective(qp, expected);
        EXPECT_NEAR(q, q_best, 1e-9 * (1 + std::fabs(q_best))) << trial;
        for (int i = 0; i < n; ++i) EXPECT_NEAR(x[i], expected[i], 1e-6) << trial << " " << i;
        on_bound += std::any_of(x.begin(), x.end(), [](double t) { return t == 0.0 || t == 1.0; });
        inside += std::any_of(x.begin(), x.end(), [](double t) { return t > 0.0 && t < 1.0; });
    }
    EXPECT_GT(on_bound, 60);
    EXPECT_GT(inside, 60);
}

TEST(BandedQP, BoxQPSatisfiesTheKKTConditions)
{
    // Long problems, semidefinite (shift 0) and definite, with many bounds active.
    std::mt19937 rng(5);
    BandedQPWork w;
    for (int trial = 0; trial < 60; ++trial) {
        const int n = 5 + 7 * trial;
        const BandedQP qp = random_problem(n, trial % 2 == 0, rng, trial % 3 == 0 ? 0.0 : 0.01, 2.0);
        std::vector<double> x;
        solve_banded_box_qp(qp, x, w);
        // The ridge (1e-10 of the mean diagonal, towards 0.5) moves the gradient by less than
        // that; the rest is rounding.
        expect_kkt(dense(qp), g_of(qp), x, 1e-8 * (1 + mean_diagonal(qp)));
    }
}

TEST(BandedQP, ActiveBoundsAreTheClampedMinimiserOfADiagonalProblem)
{
    // H = 2 I: the minimiser over the box is the unconstrained one, -g / 2, clamped.
    const int n = 9;
    BandedQP qp = constant_band(n, true, {2.0, 0.0, 0.0});
    const std::vector<double> target = {-0.5, 0.25, 1.5, 0.0, 1.0, 0.75, 3.0, -2.0, 0.5};
    for (int i = 0; i < n; ++i) qp.g[i] = -2 * target[i];
    BandedQPWork w;
    for (bool warm : {false, true}) {
        std::vector<double> x(n, 0.0);
        solve_banded_box_qp(qp, x, w, warm);
        for (int i = 0; i < n; ++i) EXPECT_NEAR(x[i], std::clamp(target[i], 0.0, 1.0), 1e-9) << i;
        EXPECT_EQ(x[0], 0.0);
        EXPECT_EQ(x[2], 1.0);
        EXPECT_EQ(x[6], 1.0);
        EXPECT_EQ(x[7], 0.0);
    }
}

TEST(BandedQP, InteriorMinimiserIsTheUnconstrainedSolution)
{
    std::mt19937 rng(6);
    BandedQPWork w;
    for (bool cyclic : {false, true}) {
        BandedQP qp = random_problem(25, cyclic, rng, 1.0);
        // g = -H x* for x* inside the box.
        std::vector<double> target(qp.n);
        std::uniform_real_distribution<double> inside(0.2, 0.8);
        for (double& t : target) t = inside(rng);
        const Eigen::VectorXd g = -dense(qp) * Eigen::Map<const Eigen::VectorXd>(target.data(), qp.n);
        for (int i = 0; i < qp.n; ++i) qp.g[i] = g[i];
        std::vector<double> x;
        solve_banded_box_qp(qp, x, w);
        for (int i = 0; i < qp.n; ++i) EXPECT_NEAR(x[i], target[i], 1e-8) << i;
    }
}

TEST(BandedQP, WarmStartsReachTheSameMinimiser)
{
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-0.5, 1.5);
    BandedQPWork w;
    for (int trial = 0; trial < 40; ++trial) {
        const BandedQP qp = random_problem(12 + trial, trial % 2 == 1, rng, 0.02, 2.0);
        std::vector<double> cold;
        solve_banded_box_qp(qp, cold, w);
        for (int start = 0; start < 4; ++start) {
            std::vector<double> x(qp.n);
            for (int i = 0; i < qp.n; ++i) x[i] = start == 0 ? cold[i] : start == 1 ? 0.0 : start == 2 ? 1.0 : u(rng);
            solve_banded_box_qp(qp, x, w, true);
            for (int i = 0; i < qp.n; ++i) EXPECT_NEAR(x[i], cold[i], 1e-7) << trial << " " << start;
        }
    }
}

TEST(BandedQP, FlatDirectionsGoToTheCentreOfTheBox)
{
    const int n = 8;
    BandedQPWork w;
    // H = 0, g = 0: every point is optimal; the ridge picks the centre. (Not cyclic: there the
    // ridge alone, 1e-310, underflows in the Schur complement; see banded_qp.h.)
    std::vector<double> x;
    solve_banded_box_qp(constant_band(n, false, {0.0, 0.0, 0.0}), x, w);
    for (double t : x) EXPECT_NEAR(t, 0.5, 1e-12);  // the ridge is a denormal number here
    // The cyclic second difference (the curvature terms of a closed loop along one direction):
    // constants are its null space, so with g = 0 the minimisers are all constant vectors, and
    // the ridge picks 0.5.
    solve_banded_box_qp(constant_band(n, true, {12.0, -8.0, 2.0}), x, w);
    for (double t : x) EXPECT_NEAR(t, 0.5, 1e-6);  // the ridge: an eigenvalue of 1e-9
}

TEST(BandedQP, DenseBoxQPMatchesBruteForce)
{
    // Full matrices (no band structure needed), n = 1 .. 6, definite and semidefinite.
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int trial = 0; trial < 300; ++trial) {
        const int n = 1 + trial % 6;
        const int rank = trial % 3 == 0 ? std::max(n - 1, 1) : n + 1;
        Eigen::MatrixXd B(rank, n);
        Eigen::VectorXd g(n);
        for (int i = 0; i < rank; ++i)
            for (int j = 0; j < n; ++j) B(i, j) = u(rng);
        for (int j = 0; j < n; ++j) g[j] = 1.5 * u(rng);
        const Eigen::MatrixXd H = B.transpose() * B;
        std::vector<double> x;
        solve_dense_box_qp(
            H, g, [&](const std::vector<double>& t) { return objective(H, g, t); }, x);
        const std::vector<double> expected = brute_force(H, g);
        EXPECT_NEAR(objective(H, g, x), objective(H, g, expected), 1e-9) << trial;
        expect_kkt(H, g, x, 1e-8);
    }
}

TEST(BandedQP, DenseBoxQPKeepsTheCentreWhenNothingIsBetter)
{
    // An objective that ranks every face alike: the start (all 0.5) stays, even where q itself
    // has a better point.
    const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(3, 3);
    const Eigen::VectorXd g = Eigen::VectorXd::Constant(3, -5.0);
    std::vector<double> x;
    solve_dense_box_qp(
        H, g, [](const std::vector<double>&) { return 1.0; }, x);
    EXPECT_EQ(x, std::vector<double>(3, 0.5));
    // With q as the objective: the minimiser, -g / 1 = 5 clamped to 1.
    solve_dense_box_qp(
        H, g,
        [&](const std::vector<double>& t) {
            double q = 0;
            for (double v : t) q += 0.5 * v * v - 5.0 * v;
            return q;
        },
        x);
    EXPECT_EQ(x, std::vector<double>(3, 1.0));
}
