// lyapcert — internal: the allocator settings of lyapcert's executables (the
// CLI, the benchmarks that measure it). A process setting: the library never
// changes it; an embedding program chooses its own.
#pragma once

#include <malloc.h>

namespace lyapcert::support {

// glibc serves blocks above 128 kB (adaptively more) with fresh mmaps and
// trims freed heap eagerly, so the N-sized buffers that the rate search and
// the solver's rounds allocate over and over page-fault anew every time —
// most of a 10⁶-sample verification on a VM, where a fault is expensive.
// Blocks up to 32 MB (glibc's largest threshold: 4·10⁶ doubles) are kept in
// the heap and up to 256 MB of freed heap is kept for reuse (the measured
// effect: docs/performance.md, "Page faults").
inline void TuneAllocator() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
}

}  // namespace lyapcert::support
