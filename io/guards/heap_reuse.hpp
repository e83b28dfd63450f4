// How the process's heap hands back freed memory: kept for reuse rather than returned to the
// kernel, so that a solve's repeated scratch buffers are not faulted in afresh each time.
#pragma once

namespace relrad {

/// Sets glibc's malloc to keep freed blocks of up to 32 MB in its heap (M_MMAP_THRESHOLD, the
/// largest glibc accepts) and to return the heap's free top to the kernel only beyond 64 MB
/// (M_TRIM_THRESHOLD). With glibc's defaults such blocks are mapped afresh and unmapped when
/// freed (a sliding threshold from 128 kB), and a solve's link builds, iterations and
/// reconstruction allocate and free them many times: the Cornell box at 500 patches and 2
/// rounds then takes 42% more page faults and 0.54 s of solve CPU time instead of 0.45 s, in
/// first touches of memory it had just given back (16 MB of top kept: no gain). The cost is
/// 5-7 MB more peak on small solves (bench_memory), counted in solve_memory. For a process
/// that solves: `relrad solve` and the solve benchmarks call it first. Idempotent; does
/// nothing where malloc is not glibc's.
void keep_freed_heap_memory();

}  // namespace relrad
