#pragma once
// The process's heap settings for large buffers.

namespace fusionmap {

/// Keeps freed buffers of up to 64 MB (32 MB on glibc before 2.35) in glibc's heap for reuse, instead of mapping each one and
/// unmapping it again on free (every 4 kB page then faults on its first touch). Image buffers of a
/// few MB per frame, and the smoother's records of about 16 MB per minute, are allocated and
/// freed again and again. The CLI calls it first thing; the benchmarks too, so that they time what
/// the commands do. Returns whether glibc took the settings (false without glibc).
bool keep_large_buffers_in_heap();

}  // namespace fusionmap
