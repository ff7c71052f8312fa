// Progress reporting from the core: a callback taking a percentage (0-100) and a short message.
// An empty callback is allowed everywhere.
#pragma once

#include <functional>

namespace featreg {

using Progress = std::function<void(int percent, const char* what)>;

inline void report(const Progress& progress, int percent, const char* what)
{
    if (progress) progress(percent, what);
}

}  // namespace featreg
