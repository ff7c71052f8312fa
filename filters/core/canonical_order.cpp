#include "canonical_order.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <thread>

#include "bending_at_scale.h"
#include "parallel.h"
#include "scratch.h"

namespace featreg {

std::vector<int> canonical_faces(int nv, const std::vector<int>& F, const std::vector<int>* rank,
                                 std::vector<int>* face, int threads)
{
    return canonical_faces(nv, F.data(), static_cast<int>(F.size() / 3), rank ? rank->data() : nullptr, face, threads);
}

std::vector<int> canonical_faces(int nv, const int* F, int nf, const int* rank, std::vector<int>* face, int threads)
{
    // Faces bucketed by their smallest corner (a counting sort), then sorted within a bucket
    // (a handful of faces) by their other two corners, as one 64-bit key, then by face: by
    // insertion up to kInsertion faces (the bucket is filled in increasing face order and the
    // insertion is stable), by std::sort beyond (a fan around one vertex). Against one std::sort
    // comparing the corners as arrays, a tenth of the time.
    //
    // The input's faces reach their vertices' ranks, and their buckets, at random (the input's
    // order is not the canonical one): the passes prefetch kAhead faces ahead, and each face is
    // scattered once into its bucket as a record of its key and index, so that the sorts and the
    // output read the records in order. On two threads, the passes over the faces split the
    // faces, and those over the buckets the buckets (each thread reads every face and writes its
    // own buckets' records alone), so the result does not depend on the threads. Together, on a
    // 1M-vertex mesh in a file's order: 2.5x faster than one thread without them.
    constexpr int kAhead = 16;
    struct Record {
        std::uint64_t rest;  // the second and third corners
        int first, face;
    };
    // The faces renumbered, each from its smallest corner.
    std::vector<int> R = scratch_pool::reused_vector<int>(3 * static_cast<size_t>(nf));
    const int* in = F;
    parallel_ranges(nf, threads, [&](int lo, int hi) {
        for (int f = lo; f < hi; ++f) {
            int a = in[3 * f], b = in[3 * f + 1], c = in[3 * f + 2];
            if (rank) {
                if (f + kAhead < hi)
                    for (int k = 0; k < 3; ++k) __builtin_prefetch(rank + in[3 * (f + kAhead) + k]);
                a = rank[a];
                b = rank[b];
                c = rank[c];
            }
            int* r = R.data() + 3 * f;
            if (a <= b && a <= c) {
                r[0] = a, r[1] = b, r[2] = c;
            } else if (b <= c) {
                r[0] = b, r[1] = c, r[2] = a;
            } else {
                r[0] = c, r[1] = a, r[2] = b;
            }
        }
    });
    // The buckets [lo, hi) of a thread, from every face.
    const int split = nf >= kParallelMinimum && threads > 1 ? 2 : 1;
    const int bucket_mid = split == 2 ? nv / 2 : nv;
    auto for_buckets = [&](auto body) {
        parallel_invoke(
            split, [&]() { body(bucket_mid, nv); }, [&]() { body(0, bucket_mid); });
    };
    ScratchArray<int> start(static_cast<size_t>(nv) + 1);
    std::fill(start.data(), start.data() + nv + 1, 0);
    for_buckets([&](int lo, int hi) {
        for (int f = 0; f < nf; ++f) {
            const int a = R[3 * f];
            if (a >= lo && a < hi) ++start[a + 1];
        }
    });
    for (int v = 0; v < nv; ++v) start[v + 1] += start[v];
    ScratchArray<Record> records(nf);
    ScratchArray<int> fill(nv);
    std::copy(start.data(), start.data() + nv, fill.data());
    for_buckets([&](int lo, int hi) {
        for (int f = 0; f < nf; ++f) {
            if (f + kAhead < nf) {
                const int ahead = R[3 * (f + kAhead)];
                if (ahead >= lo && ahead < hi) __builtin_prefetch(records.data() + fill[ahead], 1);
            }
            const int* r = R.data() + 3 * f;
            if (r[0] < lo || r[0] >= hi) continue;
            records[fill[r[0]]++] = Record{
                static_cast<std::uint64_t>(static_cast<std::uint32_t>(r[1])) << 32 | static_cast<std::uint32_t>(r[2]),
                r[0], f};
        }
    });
    constexpr long kInsertion = 16;
    const auto less = [](const Record& x, const Record& y) {
        return x.rest < y.rest || (x.rest == y.rest && x.face < y.face);
    };
    for_buckets([&](int lo, int hi) {
        for (int v = lo; v < hi; ++v) {
            Record* first = records.data() + start[v];
            Record* last = records.data() + start[v + 1];
            if (last - first > kInsertion) {
                std::sort(first, last, less);
                continue;
            }
            for (Record* x = first + 1; x < last; ++x) {
                const Record r = *x;
                Record* q = x;
                for (; q > first && q[-1].rest > r.rest; --q) *q = q[-1];
                *q = r;
            }
        }
    });
    // The output over R, whose memory it no longer needs.
    if (face) *face = huge_page_vector<int>(nf);
    parallel_ranges(nf, threads, [&](int lo, int hi) {
        for (int f = lo; f < hi; ++f) {
            const Record& r = records[f];
            R[3 * f] = r.first;
            R[3 * f + 1] = static_cast<int>(r.rest >> 32);
            R[3 * f + 2] = static_cast<int>(r.rest & 0xffffffffu);
            if (face) (*face)[f] = r.face;
        }
    });
    return R;
}

CanonicalMesh canonical_mesh(const std::vector<double>& V, const std::vector<int>& F)
{
    return canonical_mesh(V.data(), static_cast<int>(V.size() / 3), F.data(), static_cast<int>(F.size() / 3));
}

CanonicalMesh canonical_mesh(const double* V, int nv, const int* F, int nf, bool face_map)
{
    CanonicalMesh c;
    c.vertex = morton_order(V, nv);
    const int threads = machine_threads();
    ScratchArray<int> rank(nv);
    c.V = scratch_pool::reused_vector<double>(3 * static_cast<size_t>(nv));
    parallel_ranges(nv, threads, [&](int lo, int hi) {
        for (int i = lo; i < hi; ++i) {
            const int v = c.vertex[i];
            rank[v] = i;
            for (int k = 0; k < 3; ++k) c.V[3 * static_cast<size_t>(i) + k] = V[3 * static_cast<size_t>(v) + k];
        }
    });
    c.F = canonical_faces(nv, F, nf, rank.data(), face_map ? &c.face : nullptr, threads);
    return c;
}

}  // namespace featreg
