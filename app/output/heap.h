// How the process's heap treats the large buffers every frame allocates and frees.
#pragma once

namespace app {

// At the start of main(): blocks up to 32 MiB come from the heap and up to 16 MiB of its free top
// stay mapped. glibc's defaults return a freed frame plane (1 MiB at 512x512) to the kernel, so
// the next frame's pays page faults and the zeroing of fresh pages again: a third of the video
// coding's decode time at fast motion (docs/benchmarks.md, "Frame buffers kept in the heap").
// The same peak memory; larger blocks (a volume) are still mapped and returned on their own.
void KeepFrameBuffersInTheHeap();

}  // namespace app
