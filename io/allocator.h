#pragma once

// The C library's allocator tuned for flue's image-sized buffers. glibc's
// malloc serves blocks above its mmap threshold (dynamic, at most 32 MB) with
// fresh mappings and unmaps them on free, and trims the heap's top past its
// trim threshold: a job that allocates and frees buffers of megabytes block
// after block (the defect suggestions over a 228 Mpx wall, the unwrap's tiles)
// then takes a page fault for every 4 KB each time. Measured on the
// suggestions bench (tests/bench/suggest_bench.cc, 228 Mpx, 2 cores): 61.1 s
// with 29 s of it in the kernel, 30.2 s with this (peak RSS 753 -> 815 MB).
// Freed memory stays in the process for reuse: the mmap threshold at glibc's
// largest (32 MB), no trimming, 256 MB of top pad. A no-op on other C
// libraries. Call once at the start of main().

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace flue {

inline void KeepFreedMemoryForReuse() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 0x7fffffff);
  mallopt(M_TOP_PAD, 256 << 20);
#endif
}

}  // namespace flue
