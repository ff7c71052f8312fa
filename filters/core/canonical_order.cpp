#include "canonical_order.h"

#include <algorithm>
#include <array>
#include <cstdint>

#include "bending_at_scale.h"

namespace featreg {

std::vector<int> canonical_faces(int nv, const std::vector<int>& F, const std::vector<int>* rank,
                                 std::vector<int>* face)
{
    const int nf = static_cast<int>(F.size() / 3);
    const auto to = [rank](int v) { return rank ? (*rank)[v] : v; };
    // Faces bucketed by their smallest corner (a counting sort), then sorted within a bucket
    // (a handful of faces) by their other two corners, as one 64-bit key, then by face: by
    // insertion up to kInsertion faces (the bucket is filled in increasing face order and the
    // insertion is stable), by std::sort beyond (a fan around one vertex). Against one std::sort
    // comparing the corners as arrays, a quarter of canonical_mesh's time.
    std::vector<std::array<int, 3>> faces(nf);
    std::vector<int> start(nv + 1, 0);
    for (int f = 0; f < nf; ++f) {
        std::array<int, 3> r = {to(F[3 * f]), to(F[3 * f + 1]), to(F[3 * f + 2])};
        const int k = r[0] <= r[1] && r[0] <= r[2] ? 0 : (r[1] <= r[2] ? 1 : 2);
        faces[f] = {r[k], r[(k + 1) % 3], r[(k + 2) % 3]};
        ++start[faces[f][0] + 1];
    }
    for (int v = 0; v < nv; ++v) start[v + 1] += start[v];
    std::vector<int> order(nf);
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int f = 0; f < nf; ++f) order[fill[faces[f][0]]++] = f;
    auto rest = [&faces](int f) {
        return static_cast<std::uint64_t>(static_cast<std::uint32_t>(faces[f][1])) << 32 |
               static_cast<std::uint32_t>(faces[f][2]);
    };
    constexpr long kInsertion = 16;
    for (int v = 0; v < nv; ++v) {
        int* lo = order.data() + start[v];
        int* hi = order.data() + start[v + 1];
        if (hi - lo > kInsertion) {
            std::sort(lo, hi, [&rest](int a, int b) { return rest(a) < rest(b) || (rest(a) == rest(b) && a < b); });
            continue;
        }
        for (int* x = lo + 1; x < hi; ++x) {
            const int f = *x;
            const std::uint64_t key = rest(f);
            int* q = x;
            for (; q > lo && rest(q[-1]) > key; --q) *q = q[-1];
            *q = f;
        }
    }
    std::vector<int> out(F.size());
    for (int f = 0; f < nf; ++f)
        for (int k = 0; k < 3; ++k) out[3 * f + k] = faces[order[f]][k];
    if (face) *face = std::move(order);
    return out;
}

CanonicalMesh canonical_mesh(const std::vector<double>& V, const std::vector<int>& F)
{
    const int nv = static_cast<int>(V.size() / 3);
    CanonicalMesh c;
    c.vertex = morton_order(V);
    std::vector<int> rank(nv);
    for (int i = 0; i < nv; ++i) rank[c.vertex[i]] = i;
    c.V.resize(V.size());
    for (int i = 0; i < nv; ++i)
        for (int k = 0; k < 3; ++k) c.V[3 * i + k] = V[3 * c.vertex[i] + k];
    c.F = canonical_faces(nv, F, &rank, &c.face);
    return c;
}

}  // namespace featreg
