#include "pymeshlab_log.h"

#include <common/plugins/interfaces/meshlab_plugin_logger.h>

#include <cstdint>
#include <cstring>

#if defined(__linux__)
#include <dlfcn.h>
#include <link.h>
#endif

namespace featreg {

#if defined(__linux__)
namespace {

struct Search {
    std::uintptr_t code;   // an address inside the module searched (the callback)
    std::uintptr_t value;  // the value looked for
    std::uintptr_t* hit = nullptr;
    int hits = 0;
};

// dl_iterate_phdr visitor: in the module that contains `code`, scan the writable PT_LOAD
// segments (.data, .bss) outside PT_GNU_RELRO for words equal to `value`.
int scan_module(dl_phdr_info* info, size_t, void* data)
{
    auto& s = *static_cast<Search*>(data);
    bool contains_code = false;
    for (int i = 0; i < info->dlpi_phnum; ++i) {
        const ElfW(Phdr)& p = info->dlpi_phdr[i];
        const std::uintptr_t begin = info->dlpi_addr + p.p_vaddr;
        if (p.p_type == PT_LOAD && (p.p_flags & PF_X) && s.code >= begin && s.code < begin + p.p_memsz)
            contains_code = true;
    }
    if (!contains_code) return 0;
    std::uintptr_t relro_begin = 0, relro_end = 0;
    for (int i = 0; i < info->dlpi_phnum; ++i) {
        const ElfW(Phdr)& p = info->dlpi_phdr[i];
        if (p.p_type == PT_GNU_RELRO) {
            relro_begin = info->dlpi_addr + p.p_vaddr;
            relro_end = relro_begin + p.p_memsz;
        }
    }
    constexpr std::uintptr_t kWord = sizeof(std::uintptr_t);
    for (int i = 0; i < info->dlpi_phnum; ++i) {
        const ElfW(Phdr)& p = info->dlpi_phdr[i];
        if (p.p_type != PT_LOAD || !(p.p_flags & PF_W)) continue;
        std::uintptr_t a = (info->dlpi_addr + p.p_vaddr + kWord - 1) / kWord * kWord;
        const std::uintptr_t end = info->dlpi_addr + p.p_vaddr + p.p_memsz;
        for (; a + kWord <= end; a += kWord) {
            if (a >= relro_begin && a < relro_end) continue;
            auto* word = reinterpret_cast<std::uintptr_t*>(a);
            if (*word == s.value) {
                s.hit = word;
                ++s.hits;
            }
        }
    }
    return 1;  // the module was found: stop
}

}  // namespace
#endif

void forget_log_of_failed_filter(vcg::CallBackPos* cb, const GLLogStream* log, MeshLabPluginLogger& plugin)
{
#if defined(__linux__)
    if (cb == nullptr || log == nullptr) return;
    Dl_info info{};
    if (dladdr(reinterpret_cast<void*>(cb), &info) == 0 || info.dli_fname == nullptr) return;
    const char* slash = std::strrchr(info.dli_fname, '/');
    if (std::strstr(slash ? slash + 1 : info.dli_fname, "pmeshlab") == nullptr) return;
    plugin.setLog(nullptr);
    Search s{reinterpret_cast<std::uintptr_t>(cb), reinterpret_cast<std::uintptr_t>(log)};
    dl_iterate_phdr(scan_module, &s);
    if (s.hits == 1) *s.hit = 0;
#else
    (void)cb;
    (void)log;
    (void)plugin;
#endif
}

}  // namespace featreg
