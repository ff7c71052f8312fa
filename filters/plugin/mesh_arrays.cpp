#include "mesh_arrays.h"

#include <QFileInfo>

#include <common/mlexception.h>
#include <vcg/complex/allocate.h>
#include <vcg/complex/algorithms/update/bounding.h>
#include <vcg/complex/algorithms/update/normal.h>

#include "../core/canonical_order.h"
#include "../core/components.h"
#include "../core/mesh_checks.h"
#include "../core/mesh_geometry.h"
#include "../core/parallel.h"
#include "../core/scratch.h"
#include "../core/spikes.h"
#include "stages.h"

namespace featreg {

MeshArrays::~MeshArrays()
{
    scratch_pool::recycle(std::move(V));
    scratch_pool::recycle(std::move(F));
    scratch_pool::recycle(std::move(vertex));
}

MeshArrays read_mesh_arrays(const CMeshO& m)
{
    MeshArrays a;
    const CVertexO* base = m.vert.empty() ? nullptr : &m.vert[0];
    auto broken = []() {
        return MLException(
            "The mesh is broken: a face references a deleted or missing vertex. "
            "Save and reload the mesh, or run Filters > Cleaning and Repairing > "
            "Remove Unreferenced Vertices.");
    };
    // Any mesh: the live vertices and faces, in order.
    auto general = [&]() {
        a = MeshArrays{};
        std::vector<int> compact(m.vert.size(), -1);
        a.V.reserve(3 * static_cast<size_t>(m.vn));
        a.vertex.reserve(m.vn);
        for (size_t i = 0; i < m.vert.size(); ++i) {
            if (m.vert[i].IsD()) continue;
            compact[i] = static_cast<int>(a.vertex.size());
            a.vertex.push_back(static_cast<int>(i));
            const auto& p = m.vert[i].cP();
            a.V.push_back(p[0]);
            a.V.push_back(p[1]);
            a.V.push_back(p[2]);
        }
        a.F.reserve(3 * static_cast<size_t>(m.fn));
        for (const CFaceO& f : m.face) {
            if (f.IsD()) continue;
            for (int k = 0; k < 3; ++k) {
                const CVertexO* v = f.cV(k);
                const std::ptrdiff_t i = v - base;
                if (v == nullptr || i < 0 || i >= static_cast<std::ptrdiff_t>(m.vert.size()) || compact[i] < 0)
                    throw broken();
                a.F.push_back(compact[i]);
            }
        }
    };
    // A mesh without deleted elements (as loaded): vertex i is m.vert[i], and the vertices and the
    // faces are copied at once, on two threads (a twentieth of stage 1 at 1M vertices on one:
    // MeshLab's vertices and faces are large records), into scratch arrays that the canonical
    // order replaces. The deleted flags are read on the way, in case the counts do not match
    // them; then the general pass takes over.
    const size_t nv = m.vert.size(), nf = m.face.size();
    if (static_cast<size_t>(m.vn) == nv && static_cast<size_t>(m.fn) == nf) {
        ScratchArray<double> V(3 * nv);
        ScratchArray<int> F(3 * nf);
        bool deleted_vertex = false, deleted_face = false, missing = false;
        parallel_invoke(
            nv + nf >= static_cast<size_t>(kParallelMinimum) ? 2 : 1,
            [&]() {
                for (size_t i = 0; i < nv; ++i) {
                    deleted_vertex = deleted_vertex || m.vert[i].IsD();
                    const auto& p = m.vert[i].cP();
                    for (int k = 0; k < 3; ++k) V[3 * i + k] = p[k];
                }
            },
            [&]() {
                for (size_t f = 0; f < nf; ++f) {
                    deleted_face = deleted_face || m.face[f].IsD();
                    for (int k = 0; k < 3; ++k) {
                        const CVertexO* v = m.face[f].cV(k);
                        const std::ptrdiff_t i = v - base;
                        missing = missing || v == nullptr || i < 0 || i >= static_cast<std::ptrdiff_t>(nv);
                        F[3 * f + k] = static_cast<int>(i);
                    }
                }
            });
        if (!deleted_vertex && !deleted_face) {
            if (missing) throw broken();
            CanonicalMesh c =
                canonical_mesh(V.data(), static_cast<int>(nv), F.data(), static_cast<int>(nf), /*face_map=*/false);
            a.V = std::move(c.V);
            a.F = std::move(c.F);
            a.vertex = std::move(c.vertex);  // canonical vertex i is m.vert[c.vertex[i]]
            return a;
        }
    }
    general();
    CanonicalMesh c = canonical_mesh(a.V.data(), static_cast<int>(a.vertex.size()), a.F.data(),
                                     static_cast<int>(a.F.size() / 3), /*face_map=*/false);
    a.V = std::move(c.V);
    a.F = std::move(c.F);
    std::vector<int> vertex(c.vertex.size());
    for (size_t i = 0; i < c.vertex.size(); ++i) vertex[i] = a.vertex[c.vertex[i]];
    a.vertex = std::move(vertex);
    if (a.vertex.size() != m.vert.size()) a.compact = std::move(c.vertex);
    return a;
}

namespace {
template <class T>
void write_attribute(CMeshO& m, const MeshArrays& a, const char* name, const std::vector<T>& values)
{
    auto h = vcg::tri::Allocator<CMeshO>::GetPerVertexAttribute<Scalarm>(m, name);
    for (auto& v : m.vert) h[v] = 0;
    for (size_t i = 0; i < a.vertex.size(); ++i) h[a.vertex[i]] = static_cast<Scalarm>(values[i]);
}
}  // namespace

void write_vertex_attribute(CMeshO& m, const MeshArrays& a, const char* name, const std::vector<double>& values)
{
    write_attribute(m, a, name, values);
}

void write_vertex_attribute(CMeshO& m, const MeshArrays& a, const char* name, const std::vector<int>& values)
{
    write_attribute(m, a, name, values);
}

void write_vertex_and_face_selection(CMeshO& m, const MeshArrays& a, const std::vector<std::uint8_t>& selected)
{
    const int threads = machine_threads();
    // Each element's flags written by one thread; the faces read the vertices' flags once all
    // are written. The deleted vertices and faces keep theirs (they are not in a; vcg skips them).
    parallel_ranges(static_cast<int>(a.vertex.size()), threads, [&](int lo, int hi) {
        for (int i = lo; i < hi; ++i) {
            CVertexO& v = m.vert[a.vertex[i]];
            if (selected[i])
                v.SetS();
            else
                v.ClearS();
        }
    });
    parallel_ranges(static_cast<int>(m.face.size()), threads, [&](int lo, int hi) {
        for (int f = lo; f < hi; ++f) {
            CFaceO& face = m.face[f];
            if (face.IsD()) continue;
            if (face.V(0)->IsS() && face.V(1)->IsS() && face.V(2)->IsS())
                face.SetS();
            else
                face.ClearS();
        }
    });
}

void write_spikes(CMeshO& m, const MeshArrays& a, const std::vector<int>& spikes)
{
    auto h = vcg::tri::Allocator<CMeshO>::FindPerVertexAttribute<Scalarm>(m, attr::kSpike);
    if (vcg::tri::Allocator<CMeshO>::IsValidHandle(m, h)) vcg::tri::Allocator<CMeshO>::DeletePerVertexAttribute(m, h);
    if (spikes.empty()) return;
    std::vector<int> flag(a.vertex.size(), 0);
    for (int v : spikes) flag[v] = 1;
    write_vertex_attribute(m, a, attr::kSpike, flag);
}

int place_spikes_on_surface(const CMeshO& m, MeshArrays& a, const std::vector<int>& edges)
{
    auto h = vcg::tri::Allocator<CMeshO>::FindPerVertexAttribute<Scalarm>(m, attr::kSpike);
    if (!vcg::tri::Allocator<CMeshO>::IsValidHandle(m, h)) return 0;
    std::vector<int> spikes;
    for (size_t i = 0; i < a.vertex.size(); ++i)
        if (h[a.vertex[i]] != 0) spikes.push_back(static_cast<int>(i));
    if (spikes.empty()) return 0;
    a.V = with_spikes_on_surface(a.V, edges.data(), edges.size() / 2, spikes);
    return static_cast<int>(spikes.size());
}

void write_vertex_quality(CMeshO& m, const MeshArrays& a, const std::vector<double>& values)
{
    for (size_t i = 0; i < a.vertex.size(); ++i) m.vert[a.vertex[i]].Q() = static_cast<Scalarm>(values[i]);
}

QString layer_label(const MeshModel& mm, const QString& what)
{
    QString base = QFileInfo(mm.label()).completeBaseName();
    base.replace('.', '_');
    return (base.isEmpty() ? QString("mesh") : base) + " " + what;
}

QString stored_kind_prefix(const CMeshO& m)
{
    auto h = vcg::tri::Allocator<CMeshO>::FindPerMeshAttribute<int>(m, attr::kFeatureKind);
    if (!vcg::tri::Allocator<CMeshO>::IsValidHandle(m, h)) return "";
    return h() == 1 ? "concave " : "convex ";
}

std::vector<int> selected_regions(const CMeshO& m, const MeshArrays& a, const EdgeTopology& topo,
                                  const std::vector<double>& areas, const char* what_for, int& regions,
                                  const MeshLabPluginLogger& logger)
{
    // A selected vertex that belongs to no face (an unreferenced point) has no surface around it:
    // it is no region, and it is said in the log.
    std::vector<std::uint8_t> on_face(a.vertex.size(), 0);
    for (int v : a.F) on_face[v] = 1;
    std::vector<std::uint8_t> selected(a.vertex.size());
    size_t count = 0, ignored = 0;
    for (size_t i = 0; i < a.vertex.size(); ++i) {
        const bool s = m.vert[a.vertex[i]].IsS();
        selected[i] = s && on_face[i];
        count += selected[i];
        ignored += s && !on_face[i];
    }
    if (ignored) logger.log("%zu selected vertices belong to no face and were ignored", ignored);
    if (count == 0)
        throw MLException(QString(ignored ? "No vertex of a face is selected (only vertices that belong to no "
                                            "face): "
                                          : "No vertex is selected: ") +
                          what_for);
    const VertexAdjacency adj = build_vertex_adjacency(static_cast<int>(a.vertex.size()), topo);
    return label_components_by_weight(adj, selected, areas, regions);
}

void add_polyline_layer(MeshDocument& md, const QString& label, const std::vector<Polyline>& lines,
                        const char* id_attribute, const vcg::Color4b& colour)
{
    MeshModel* layer = md.addNewMesh("", label, false);
    CMeshO& m = layer->cm;
    layer->updateDataMask(MeshModel::MM_VERTQUALITY | MeshModel::MM_VERTCOLOR | MeshModel::MM_COLOR);
    m.C() = colour;
    size_t nverts = 0, nedges = 0;
    for (const Polyline& l : lines) {
        const size_t n = l.points.size() / 3;
        nverts += n;
        nedges += n < 2 ? 0 : (l.closed ? n : n - 1);
    }
    if (nverts == 0) return;
    auto vi = vcg::tri::Allocator<CMeshO>::AddVertices(m, nverts);
    auto ei = nedges ? vcg::tri::Allocator<CMeshO>::AddEdges(m, nedges) : m.edge.end();
    auto id = vcg::tri::Allocator<CMeshO>::GetPerVertexAttribute<Scalarm>(m, id_attribute);
    CVertexO* base = &*vi;
    size_t at = 0;
    for (const Polyline& l : lines) {
        const size_t n = l.points.size() / 3, first = at;
        for (size_t i = 0; i < n; ++i, ++at) {
            base[at].P() = Point3m(l.points[3 * i], l.points[3 * i + 1], l.points[3 * i + 2]);
            base[at].Q() = static_cast<Scalarm>(l.id);
            base[at].C() = colour;
            if (l.normals.size() == l.points.size())
                base[at].N() = Point3m(l.normals[3 * i], l.normals[3 * i + 1], l.normals[3 * i + 2]);
            id[base[at]] = static_cast<Scalarm>(l.id);
        }
        const size_t edges = n < 2 ? 0 : (l.closed ? n : n - 1);
        for (size_t i = 0; i < edges; ++i, ++ei) {
            ei->V(0) = base + first + i;
            ei->V(1) = base + first + (i + 1) % n;
        }
    }
    vcg::tri::UpdateBounding<CMeshO>::Box(m);
}

}  // namespace featreg

namespace featreg {

void add_cut_layer(MeshDocument& md, const QString& label, const MeshArrays& a, const CutMesh& cut,
                   const std::vector<double>& quality, const char* region_attribute, const vcg::Color4b& inside)
{
    MeshModel* layer = md.addNewMesh("", label, false);
    CMeshO& m = layer->cm;
    layer->updateDataMask(MeshModel::MM_FACECOLOR | (quality.empty() ? 0 : MeshModel::MM_VERTQUALITY));
    const size_t nv = cut.V.size() / 3, nf = cut.F.size() / 3;
    if (nf == 0) return;
    auto vi = vcg::tri::Allocator<CMeshO>::AddVertices(m, nv);
    auto fi = vcg::tri::Allocator<CMeshO>::AddFaces(m, nf);
    // Layer vertex of each cut-mesh vertex: the source's vertices where the source has them.
    std::vector<int> slot(nv);
    for (size_t i = 0; i < nv; ++i)
        slot[i] = i < static_cast<size_t>(cut.source_vertices) ? a.compact_index(i) : static_cast<int>(i);
    CVertexO* v = &*vi;
    for (size_t i = 0; i < nv; ++i) {
        CVertexO& out = v[slot[i]];
        out.P() = Point3m(cut.V[3 * i], cut.V[3 * i + 1], cut.V[3 * i + 2]);
        if (quality.empty()) continue;
        const size_t p = i - cut.source_vertices;
        out.Q() = static_cast<Scalarm>(i < static_cast<size_t>(cut.source_vertices)
                                           ? quality[i]
                                           : cut.point_t[p] * quality[cut.point_inside[p]] +
                                                 (1 - cut.point_t[p]) * quality[cut.point_outside[p]]);
    }
    auto region = vcg::tri::Allocator<CMeshO>::GetPerFaceAttribute<Scalarm>(m, region_attribute);
    CFaceO* f = &*fi;
    for (size_t i = 0; i < nf; ++i) {
        for (int k = 0; k < 3; ++k) f[i].V(k) = v + slot[cut.F[3 * i + k]];
        const bool in = cut.face_region[i] >= 0;
        region[f[i]] = static_cast<Scalarm>(cut.face_region[i]);
        f[i].C() = in ? inside : palette::kSurface;
        if (in) {
            f[i].SetS();
            for (int k = 0; k < 3; ++k) f[i].V(k)->SetS();
        }
    }
    vcg::tri::UpdateNormal<CMeshO>::PerFaceNormalized(m);
    vcg::tri::UpdateNormal<CMeshO>::PerVertexNormalized(m);
    vcg::tri::UpdateBounding<CMeshO>::Box(m);
}

std::vector<double> read_vertex_quality(const MeshModel& mm, const MeshArrays& a)
{
    std::vector<double> q;
    if (!mm.hasDataMask(MeshModel::MM_VERTQUALITY)) return q;
    q.reserve(a.vertex.size());
    for (int i : a.vertex) q.push_back(mm.cm.vert[i].cQ());
    return q;
}

}  // namespace featreg
