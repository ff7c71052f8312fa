#include "stale_attributes.h"

#include <set>
#include <typeinfo>
#include <vector>

#include <vcg/complex/allocate.h>

namespace featreg {

namespace {

// The attributes of `attributes` of type T bound to another container than `container`,
// replaced by copies bound to it.
template <class T, class Container>
int rebind(std::set<vcg::PointerToAttribute>& attributes, Container& container)
{
    using Data = vcg::SimpleTempData<Container, T>;
    std::vector<vcg::PointerToAttribute> stale;
    for (const vcg::PointerToAttribute& p : attributes)
        if (p._type == typeid(T) && p._handle && &static_cast<Data*>(p._handle)->c != &container) stale.push_back(p);
    for (vcg::PointerToAttribute p : stale) {
        attributes.erase(p);
        Data* old = static_cast<Data*>(p._handle);
        Data* fresh = new Data(container);
        // The values by index (never through the dead container); the sizes agree, as the copy
        // made them, but a shorter old array leaves the rest default.
        const size_t n = std::min(fresh->data.size(), old->data.size());
        for (size_t i = 0; i < n; ++i) fresh->data[i] = old->data[i];
        delete old;  // owned by m alone: the temporary left with m's old (empty) sets
        p._handle = fresh;
        attributes.insert(p);
    }
    return static_cast<int>(stale.size());
}

}  // namespace

int rebind_stale_attributes(CMeshO& m)
{
    return rebind<Scalarm>(m.vert_attr, m.vert) + rebind<Point3m>(m.vert_attr, m.vert) +
           rebind<Scalarm>(m.face_attr, m.face) + rebind<Point3m>(m.face_attr, m.face);
}

}  // namespace featreg
