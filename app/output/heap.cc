#include "app/output/heap.h"

#include <malloc.h>

namespace app {

void KeepFrameBuffersInTheHeap() {
  // Setting either turns off glibc's adjustment of both by the blocks freed (which, starting at
  // 128 KiB, trims the heap after each frame). 32 MiB is the largest mmap threshold it accepts;
  // 16 MiB of free top per thread heap bounds what a server of many sessions keeps.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 16 << 20);
}

}  // namespace app
