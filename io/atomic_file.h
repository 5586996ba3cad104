// Output files are written whole or not at all: to a temporary name in the same folder,
// flushed, then renamed into place (rename is atomic on POSIX file systems). An interrupted
// run leaves the old file or the new one, never a torn one.
#ifndef LPCAL_IO_ATOMIC_FILE_H_
#define LPCAL_IO_ATOMIC_FILE_H_

#include <functional>
#include <ostream>
#include <string>

namespace lpcal {

// Calls write(stream) on a temporary file beside `path`, then renames it to `path`.
// Throws std::runtime_error (naming the file) if anything fails; the temporary is removed.
void WriteFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// Same file (after resolving links and relative paths)? False if either does not exist.
bool SameFile(const std::string& a, const std::string& b);

}  // namespace lpcal

#endif  // LPCAL_IO_ATOMIC_FILE_H_
