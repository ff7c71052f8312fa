#pragma once
// A failed filter under pymeshlab must not leave pymeshlab's log pointing at a MeshSet that
// Python may free next.

#include <wrap/callback.h>  // vcg::CallBackPos

class GLLogStream;
class MeshLabPluginLogger;

namespace featreg {

/// Called by the plugin just before a filter of it throws. `cb` is the progress callback the
/// filter was given and `log` the document's log (`MeshDocument::Log`).
///
/// pymeshlab 2025.7 (`applyFilterRPL` in src/pymeshlab/pymeshlab/helpers/meshset_helper.cpp)
/// points its static `VerbosityManager::staticLogger` at the MeshSet's log before it applies a
/// filter, and sets it back to null only after the filter succeeded; with verbosity on, it also
/// leaves the plugin's own log (`setLog`) pointing there. Once that MeshSet is freed, the next
/// mesh loaded anywhere in the process logs its progress through the dangling pointer:
/// heap corruption, "malloc(): smallbin double linked list corrupted", SIGSEGV.
///
/// The variable is not exported and pymeshlab's module is stripped, so it is found by its value:
/// when `cb` is code of pymeshlab's module, the one pointer-aligned word in that module's
/// writable data (outside its read-only-after-relocation part) that holds `log` is set to null,
/// as pymeshlab itself does after a filter that succeeds. If no word or more than one holds
/// it, nothing is written. `plugin`'s log is set to null as well. Under MeshLab desktop (whose
/// callback lives elsewhere, and which sets the plugin's log before every filter) this does
/// nothing. tests/test_failed_filter_loop.py runs the loop that crashed without it.
void forget_log_of_failed_filter(vcg::CallBackPos* cb, const GLLogStream* log, MeshLabPluginLogger& plugin);

}  // namespace featreg
