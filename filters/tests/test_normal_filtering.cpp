// Bilateral normal filtering and vertex updating, the normal noise level (filters/core/normal_filtering.h),
// and stage 1's denoise_iterations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "feature_weights.h"
#include "mesh_checks.h"
#include "normal_filtering.h"
#include "test_meshes.h"

using namespace featreg;

namespace {

const double kPi = std::acos(-1.0);

// A flat n x n grid with noise of `sigma` edge lengths along its normal (z).
test::Mesh noisy_grid(int n, double sigma, unsigned seed)
{
    test::Mesh m = test::grid(n, n);
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, sigma);
    for (int v = 0; v < m.nv(); ++v) m.V[3 * v + 2] = noise(rng);
    return m;
}

// An n x n grid lifted onto the paraboloid z = 0.05 r^2 about its centre: a smooth bowl of
// curvature 0.1 per grid spacing.
test::Mesh bowl(int n)
{
    test::Mesh m = test::grid(n, n);
    for (int v = 0; v < m.nv(); ++v) {
        const double x = m.V[3 * v] - n / 2.0, y = m.V[3 * v + 1] - n / 2.0;
        m.V[3 * v + 2] = 0.05 * (x * x + y * y);
    }
    return m;
}

double rms_z(const std::vector<double>& V)
{
    double sum = 0;
    for (size_t i = 2; i < V.size(); i += 3) sum += V[i] * V[i];
    return std::sqrt(sum / static_cast<double>(V.size() / 3));
}

// The largest |hinge angle| of the mesh's edges (NaN for border edges skipped).
double largest_hinge(const std::vector<double>& V, const std::vector<int>& F)
{
    const EdgeTopology topo = build_edge_topology(static_cast<int>(V.size() / 3), F);
    double best = 0;
    for (const double d : hinge_angles(V, F, topo))
        if (!std::isnan(d)) best = std::max(best, std::abs(d));
    return best;
}

}  // namespace

TEST(NormalFiltering, NoiseOnAFlatGridFalls)
{
    const test::Mesh m = noisy_grid(60, 0.2, 7);
    DenoiseOptions o;
    const std::vector<double> X = bilateral_denoised(m.V, m.F, o);
    EXPECT_LT(rms_z(X), rms_z(m.V) / 3);
    EXPECT_LT(largest_hinge(X, m.F), largest_hinge(m.V, m.F) / 2);
}

TEST(NormalFiltering, ACubeStaysACube)
{
    // Flat faces and 90-degree creases: across a crease the normals differ by sqrt(2), far beyond
    // sigma_r (a range weight of exp(-1 / 0.35^2) = 3e-4), so the crease hardly rounds: no vertex
    // moves by 0.01 edge lengths, and the creases keep their 90 degrees within 1%.
    const test::Mesh m = test::cube(6);
    const std::vector<double> X = bilateral_denoised(m.V, m.F, DenoiseOptions{});
    for (size_t i = 0; i < X.size(); ++i) EXPECT_NEAR(X[i], m.V[i], 0.01);
    EXPECT_NEAR(largest_hinge(X, m.F), kPi / 2, 0.01 * kPi / 2);
}

TEST(NormalFiltering, ANoisyCubeKeepsItsCreases)
{
    test::Mesh m = test::cube(12);
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0.0, 0.1);
    for (double& x : m.V) x += noise(rng);
    const std::vector<double> X = bilateral_denoised(m.V, m.F, DenoiseOptions{});
    // The creases keep about 90 degrees: the largest hinge angle stays near pi / 2, and the
    // vertices inside the faces come back towards their planes (x = 0 and x = 12, ...).
    EXPECT_GT(largest_hinge(X, m.F), 0.8 * kPi / 2);
    double before = 0, after = 0;
    int inside = 0;
    const test::Mesh clean = test::cube(12);
    for (int v = 0; v < m.nv(); ++v) {
        const double* p = clean.V.data() + 3 * v;
        for (int k = 0; k < 3; ++k) {
            if (p[k] != 0 && p[k] != 12) continue;
            const int i = (k + 1) % 3, j = (k + 2) % 3;
            if (p[i] < 2 || p[i] > 10 || p[j] < 2 || p[j] > 10) continue;  // away from the creases
            before += std::pow(m.V[3 * v + k] - p[k], 2);
            after += std::pow(X[3 * v + k] - p[k], 2);
            ++inside;
        }
    }
    ASSERT_GT(inside, 300);
    EXPECT_LT(after, before / 4);
}

TEST(NormalFiltering, InvariantUnderThreadsScalingAndRotation)
{
    const test::Mesh m = noisy_grid(60, 0.2, 3);  // 7,200 faces: the parallel path
    DenoiseOptions one, two;
    one.threads = 1;
    two.threads = 2;
    const std::vector<double> X1 = bilateral_denoised(m.V, m.F, one), X2 = bilateral_denoised(m.V, m.F, two);
    EXPECT_EQ(X1, X2);
    // Scaled by 7 and rotated by 30 degrees about z: the same positions, scaled and rotated.
    const double c = std::cos(kPi / 6), s = std::sin(kPi / 6);
    std::vector<double> W(m.V.size());
    for (int v = 0; v < m.nv(); ++v) {
        const double x = m.V[3 * v], y = m.V[3 * v + 1], z = m.V[3 * v + 2];
        W[3 * v] = 7 * (c * x - s * y);
        W[3 * v + 1] = 7 * (s * x + c * y);
        W[3 * v + 2] = 7 * z;
    }
    const std::vector<double> Y = bilateral_denoised(W, m.F, one);
    for (int v = 0; v < m.nv(); ++v) {
        const double x = X1[3 * v], y = X1[3 * v + 1], z = X1[3 * v + 2];
        EXPECT_NEAR(Y[3 * v], 7 * (c * x - s * y), 1e-9);
        EXPECT_NEAR(Y[3 * v + 1], 7 * (s * x + c * y), 1e-9);
        EXPECT_NEAR(Y[3 * v + 2], 7 * z, 1e-9);
    }
}

TEST(NormalFiltering, ZeroIterationsAndUnreferencedVertices)
{
    test::Mesh m = noisy_grid(4, 0.2, 1);
    DenoiseOptions none;
    none.iterations = 0;
    EXPECT_EQ(bilateral_denoised(m.V, m.F, none), m.V);
    m.V.insert(m.V.end(), {100.0, 100.0, 100.0});  // a vertex of no face keeps its place
    const std::vector<double> X = bilateral_denoised(m.V, m.F, DenoiseOptions{});
    EXPECT_EQ(X[X.size() - 3], 100.0);
    EXPECT_EQ(X[X.size() - 1], 100.0);
}

TEST(FeatureWeights, DenoiseIterationsLowerTheNoiseOfTheWeights)
{
    // On a noisy flat grid the bending of the denoised copy is smaller than that of the grid
    // itself; at scale 0 and with 0 iterations the option changes nothing.
    const test::Mesh m = noisy_grid(60, 0.2, 5);
    FeatureWeightsOptions o;
    o.normalization = WeightNormalization::Radians;
    o.denoise_iterations = 0;
    const FeatureWeights plain = compute_feature_weights(m.V, m.F, o);
    o.denoise_iterations = 10;
    const FeatureWeights denoised = compute_feature_weights(m.V, m.F, o);
    EXPECT_EQ(plain.denoise_iterations_used, 0);
    EXPECT_EQ(denoised.denoise_iterations_used, 10);
    EXPECT_EQ(denoised.radius, plain.radius);        // the mesh's own radius
    EXPECT_EQ(denoised.roughness, plain.roughness);  // and noise level
    auto median = [](const FeatureWeights& w) {
        std::vector<double> a(w.convex.size());
        for (size_t i = 0; i < a.size(); ++i) a[i] = std::max(w.convex[i], w.concave[i]);
        std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
        return a[a.size() / 2];
    };
    EXPECT_LT(median(denoised), median(plain) / 2);
    o.scale = 0;
    const FeatureWeights eq1 = compute_feature_weights(m.V, m.F, o);
    EXPECT_EQ(eq1.denoise_iterations_used, 0);
    o.denoise_iterations = 0;
    EXPECT_EQ(compute_feature_weights(m.V, m.F, o).convex, eq1.convex);
    o.denoise_iterations = kMaximumDenoiseIterations + 1;
    EXPECT_THROW(compute_feature_weights(m.V, m.F, o), InputError);
    o.denoise_iterations = kAutoDenoise - 1;
    EXPECT_THROW(compute_feature_weights(m.V, m.F, o), InputError);
}

TEST(NormalNoiseLevel, MeasuresTheNoiseNotTheCurvature)
{
    // Noise of sigma grid spacings along z: about 0.9 sigma in mean edge lengths (1.138 spacings
    // on this grid); a smooth paraboloid of curvature 0.1 per spacing, and a flat grid, about 0.
    const double mean_edge = (2.0 + std::sqrt(2.0)) / 3.0;
    for (const double sigma : {0.05, 0.1, 0.2}) {
        const test::Mesh m = noisy_grid(80, sigma, 7);
        const double level = normal_noise_level(m.V, m.F, mean_edge);
        EXPECT_GT(level, 0.75 * sigma / mean_edge) << sigma;
        EXPECT_LT(level, 1.0 * sigma / mean_edge) << sigma;
    }
    const test::Mesh smooth = bowl(40);
    EXPECT_LT(normal_noise_level(smooth.V, smooth.F, mean_edge), 0.01);
    const test::Mesh flat = test::grid(5, 5);
    EXPECT_EQ(normal_noise_level(flat.V, flat.F, mean_edge), 0.0);
    EXPECT_EQ(normal_noise_level(flat.V, {}, mean_edge), 0.0);
}

TEST(NormalNoiseLevel, IndependentOfScaleRotationAndOrder)
{
    const test::Mesh m = noisy_grid(30, 0.15, 2);
    const double level = normal_noise_level(m.V, m.F, 1.0);
    EXPECT_EQ(normal_noise_level(m.V, m.F, 1.0, 1), level);  // one part or two: the same sums
    test::Mesh turned = m;  // scaled by 1000, turned 0.5 rad about z and about x, moved
    const double c = std::cos(0.5), s = std::sin(0.5);
    for (int v = 0; v < m.nv(); ++v) {
        const double x = m.V[3 * v], y = m.V[3 * v + 1], z = m.V[3 * v + 2];
        const double x1 = c * x - s * y, y1 = s * x + c * y;
        turned.V[3 * v] = 1e3 * x1 + 5;
        turned.V[3 * v + 1] = 1e3 * (c * y1 - s * z) - 2;
        turned.V[3 * v + 2] = 1e3 * (s * y1 + c * z) + 1;
    }
    EXPECT_NEAR(normal_noise_level(turned.V, turned.F, 1e3), level, 1e-4 * level);  // float sums
    std::vector<int> perm;
    const test::Mesh p = test::permuted(m, perm, 11);
    EXPECT_NEAR(normal_noise_level(p.V, p.F, 1.0), level, 1e-4 * level);
}

TEST(FeatureWeights, AutomaticDenoisingOnlyOnStrongNoise)
{
    // The default (kAutoDenoise) leaves a flat grid with noise of 0.04 spacings as it is and
    // denoises one with 0.2, exactly as kAutoDenoiseIterations given explicitly would; a flat
    // copy (a noisy CAD face) is denoised like any other.
    FeatureWeightsOptions o;
    o.normalization = WeightNormalization::Radians;
    ASSERT_EQ(o.denoise_iterations, kAutoDenoise);
    const test::Mesh mild = noisy_grid(50, 0.04, 3), strong = noisy_grid(50, 0.2, 3);
    const FeatureWeights a = compute_feature_weights(mild.V, mild.F, o);
    EXPECT_EQ(a.denoise_iterations_used, 0);
    if (a.noise_level >= 0) EXPECT_LT(a.noise_level, kAutoDenoiseLevel);
    const FeatureWeights b = compute_feature_weights(strong.V, strong.F, o);
    EXPECT_GE(b.roughness, kNoiseRoughness);
    EXPECT_GE(b.noise_level, kAutoDenoiseLevel);
    EXPECT_EQ(b.denoise_iterations_used, kAutoDenoiseIterations);
    o.denoise_iterations = kAutoDenoiseIterations;
    EXPECT_EQ(compute_feature_weights(strong.V, strong.F, o).convex, b.convex);
    o.denoise_iterations = 0;
    EXPECT_EQ(compute_feature_weights(mild.V, mild.F, o).convex, a.convex);
    // A smooth bowl: its roughness rules that noise out, and the level is not measured.
    const test::Mesh smooth = bowl(40);
    o.denoise_iterations = kAutoDenoise;
    const FeatureWeights c = compute_feature_weights(smooth.V, smooth.F, o);
    EXPECT_LT(c.roughness, kNoiseRoughness);
    EXPECT_EQ(c.noise_level, -1.0);
    EXPECT_EQ(c.denoise_iterations_used, 0);
    // The strong noise on all but the last rows of the grid, which are exactly flat: at least
    // kNoiselessFlatEdgeShare of the edges then rule noise out, and the level is not measured.
    test::Mesh part = strong;
    for (int v = 0; v < part.nv(); ++v)
        if (part.V[3 * v + 1] > 40) part.V[3 * v + 2] = 0;
    const FeatureWeights d = compute_feature_weights(part.V, part.F, o);
    EXPECT_GE(d.roughness, kNoiseRoughness);
    EXPECT_GE(d.flat_edge_share, kNoiselessFlatEdgeShare);
    EXPECT_EQ(d.noise_level, -1.0);
    EXPECT_EQ(d.denoise_iterations_used, 0);
}

TEST(FeatureWeights, TheUnitOfADenoisedCopyTakesItsShareOfTheNoise)
{
    // The noise level of the unit on a denoised copy is kDenoisedNoiseShare of the mesh's: on a
    // noisy flat grid (no feature), where the unit is that noise level alone, the unit of the
    // copy is kDenoisedNoiseShare times the unit of the mesh as given, whose roughness both use.
    FeatureWeightsOptions o;
    const test::Mesh strong = noisy_grid(50, 0.2, 3);
    o.denoise_iterations = 0;
    const FeatureWeights given = compute_feature_weights(strong.V, strong.F, o);
    o.denoise_iterations = kAutoDenoiseIterations;
    const FeatureWeights copy = compute_feature_weights(strong.V, strong.F, o);
    ASSERT_EQ(copy.denoise_iterations_used, kAutoDenoiseIterations);
    EXPECT_DOUBLE_EQ(copy.roughness, given.roughness);
    const double noise = kNoiseFactor * given.roughness / (o.scale * o.scale);
    EXPECT_NEAR(given.scale, noise, 1e-12 * noise);
    EXPECT_NEAR(copy.scale, kDenoisedNoiseShare * noise, 1e-12 * noise);
}

TEST(FeatureWeights, ReportsProgressInOrder)
{
    // From 0 to 100 in order, the denoising's steps among them where it applies.
    const test::Mesh m = noisy_grid(30, 0.4, 3);
    for (const int iterations : {0, 10}) {
        FeatureWeightsOptions o;
        o.denoise_iterations = iterations;
        std::vector<int> seen;
        int denoising = 0;
        compute_feature_weights(m.V, m.F, o, [&](int pc, const char* what) {
            seen.push_back(pc);
            denoising += std::string(what).find("Denoising") == 0;
        });
        ASSERT_FALSE(seen.empty());
        EXPECT_EQ(seen.front(), 0);
        EXPECT_EQ(seen.back(), 100);
        EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
        EXPECT_EQ(denoising, 2 * iterations);
    }
}
