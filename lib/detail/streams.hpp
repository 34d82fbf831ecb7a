#pragma once
// Shared by io (the PLY reader) and repair (add_face): both silence or capture OpenMesh's
// diagnostics by swapping the buffers of the process-global std::cerr / std::clog, so two
// threads doing it at once would restore each other's (by then destroyed) buffer. Every such
// swap holds this lock for as long as the swap lasts.

#include <mutex>

namespace diskify::detail {

/// The one lock of every std::cerr / std::clog buffer swap in the library.
inline std::mutex& standard_streams_mutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace diskify::detail
