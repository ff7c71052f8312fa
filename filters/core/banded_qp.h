// Box-constrained convex quadratic programmes with a banded Hessian:
//
//   minimise  q(x) = 1/2 x^T H x + g^T x   over x in [0, 1]^n,
//
// H symmetric positive semidefinite and pentadiagonal: H(i, j) = 0 when i and j are more than two
// apart, counted along 0, 1, ..., n - 1 or, for a cyclic problem, around the cycle (n - 1 and 0
// are neighbours). Stage 3 solves one per contour loop: the internal energy I(C) of Eq. 17-19 is
// such a quadratic in the loop's t's (each term couples points at most two steps apart), closed
// loops giving cyclic problems (smooth_contour.h; docs/design.md#stage-3-keeps-each-regions-topology).
//
// The method (solve_banded_box_qp) is a primal active-set method whose equality subproblems
// (solve_free_variables) split into independent pentadiagonal systems, solved by banded LDL^T in
// O(n) each, polished by projected Gauss-Seidel. Small problems (n < 5, where the band form
// would store an entry twice) go to solve_dense_box_qp, which enumerates the faces of the box.
//
// All functions take their scratch arrays from a BandedQPWork that the caller keeps from one
// problem to the next, so that a solve allocates nothing once the arrays have grown.
#pragma once

#include <Eigen/Dense>

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace featreg {

// One row of a symmetric band of half-width 2: {M(i, i), M(i, i + 1), M(i, i + 2)}.
using Band = std::array<double, 3>;

// H and g of a banded problem: h[i][k] = H(i, i + k) for k = 0, 1, 2, the column taken mod n when
// `cyclic` (only the upper half is stored, H is symmetric; n >= 5 for a cyclic problem, so that
// each pair of indices is at most once within two steps). Entries that would run past n - 1 in
// a non-cyclic problem are ignored.
struct BandedQP {
    int n = 0;
    bool cyclic = false;
    std::vector<Band> h;
    std::vector<double> g;
    // H(i, j) for 0 <= i, j < n; 0 beyond (cyclic) distance 2.
    double at(int i, int j) const
    {
        int k = j - i;
        if (cyclic && k < 0) k += n;
        if (k >= 0 && k <= 2) return h[i][k];
        k = i - j;
        if (cyclic && k < 0) k += n;
        if (k >= 0 && k <= 2) return h[j][k];
        return 0.0;
    }
};

// The factors of M = L D L^T for a pentadiagonal M: D the pivots, e1[i] = L(i, i - 1) and
// e2[i] = L(i, i - 2) (0 where i - 1 or i - 2 < 0).
struct PentadiagonalLDLT {
    std::vector<double> D, e1, e2;
};

// Scratch arrays of the solvers below; `ridged` is solve_banded_box_qp's copy of the problem.
struct BandedQPWork {
    BandedQP ridged;
    std::vector<std::uint8_t> state, is_free;
    std::vector<double> x, y;
    std::vector<int> fr;
    std::vector<Band> M, A;
    std::vector<double> r, c0, c1, X0, X1, z;
    PentadiagonalLDLT ldlt;
};

// Banded LDL^T of the symmetric pentadiagonal matrix of order n whose rows are m[0 .. n-1]
// (m[n-1][1], m[n-2][2] and m[n-1][2] are not read), in O(n), into f.
// min_pivot > 0: stops at the first pivot D_i that is not above min_pivot * M(i, i) (a matrix
// that is not clearly positive definite) and returns false; otherwise returns true.
bool factor_pentadiagonal(const Band* m, int n, PentadiagonalLDLT& f, double min_pivot = 0);

// Solves L D L^T x = r with the factors of factor_pentadiagonal; x holds r on entry.
void solve_factored(const PentadiagonalLDLT& f, int n, double* x);

// Solves M x = r for a symmetric positive definite pentadiagonal M (rows m, as above); x holds r
// on entry.
void solve_pentadiagonal(const Band* m, int n, double* x, PentadiagonalLDLT& f);

// Solves M x = r for a symmetric positive definite cyclic pentadiagonal M of order n >= 5, with
// M(i, (i + k) mod n) = m[i][k]: the last two variables are eliminated by their Schur complement,
// which leaves an ordinary pentadiagonal system for the others. x holds r on entry.
void solve_cyclic_pentadiagonal(const Band* m, int n, double* x, BandedQPWork& w);

// The equality subproblem of the active-set method: with the variables that are not free fixed
// at their values in x, solves H_FF x_F = -(g_F + H_FB x_B) for the free ones (is_free[i] != 0)
// and writes x_F into x. In the order of the indices, the free variables restricted to H form
// pentadiagonal systems (the restriction only shortens distances). Two free variables are coupled
// when at most one fixed variable lies between them, so the free variables split into
// independent groups at every gap of two or more fixed ones; a cyclic problem without such a gap
// is one cyclic system (dense when it has fewer than five variables). H_FF must be definite.
// Requires qp.n >= 5.
void solve_free_variables(const BandedQP& qp, const std::vector<std::uint8_t>& is_free, std::vector<double>& x,
                          BandedQPWork& w);

// The exact minimiser of q over [0, 1]^n (qp.n >= 5), into x: a primal active-set method whose
// equality subproblems are banded solves (solve_free_variables), polished by three sweeps of
// projected Gauss-Seidel. A ridge of 1e-10 times the mean diagonal of H towards the centre of the
// box (q + ridge/2 |x - 0.5|^2) makes the Hessian definite where q is flat in some direction; on
// stage 3's energies it changes the minimum by less than 1e-9 relative. A bound is released when
// its multiplier is wrong by more than 1e-14 times the mean diagonal.
// The method starts from x = 0.5 with no bound active, or with `warm` from the given x (clamped
// to the box), the bounds it touches active: the same minimiser, in fewer steps when x is close.
// Stops after 4 n + 20 active-set steps at most.
// The ridge is relative, so H must not be negligible next to g: with H = 0 and g != 0 (a linear
// programme) the steps overflow and x is NaN, and so it is for H = 0 in a cyclic problem (the
// ridge alone, 1e-310, underflows in the Schur complement). Stage 3's Hessians are of the order
// of 1 (lengths in mean edge lengths), and H = 0 there comes with g = 0.
void solve_banded_box_qp(const BandedQP& qp, std::vector<double>& x, BandedQPWork& w, bool warm = false);

// The minimiser of q over [0, 1]^n for a small dense H (n x n, symmetric, n <= 8 or so: 3^n
// faces), into x: on every face of the box (each variable free, at 0 or at 1) the stationary point
// of q with H + 1e-10 (mean diagonal) I is solved for, and of those inside the box the one with
// the lowest `objective` (q, or q plus a constant, evaluated as the caller computes it) is kept;
// x = 0.5 (all variables) when none is below that start. Ties keep the first face in the order
// of the base-3 codes (digit i: variable i free, at 0, at 1).
void solve_dense_box_qp(Eigen::MatrixXd H, const Eigen::VectorXd& g,
                        const std::function<double(const std::vector<double>&)>& objective, std::vector<double>& x);

}  // namespace featreg
