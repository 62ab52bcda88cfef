#include "app/output/heap.h"

#include <malloc.h>

namespace app {

void KeepFrameBuffersInTheHeap() {
  // Setting either turns off glibc's adjustment of both by the blocks freed (which, starting at
  // 128 KiB, trims the heap after each frame). 32 MiB is the largest mmap threshold it accepts.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
}

}  // namespace app
