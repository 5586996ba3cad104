// A whole file's bytes in memory, followed by zero padding (for parsers that read whole
// blocks past the end: io/scans_simdjson.h). Read with read(2) into anonymous memory that
// asks for transparent huge pages: on the 2-core build machine (a VM) the 47 MB scans file
// of a full-density calibration then reads in 0.01-0.07 s instead of 0.12 s, the rest being
// page faults of fresh memory (measured: docs/benchmarks.md, "Reading"). The file is copied,
// not mapped: a file truncated while it is read cannot fault the process.
#ifndef LPCAL_IO_FILE_TEXT_H_
#define LPCAL_IO_FILE_TEXT_H_

#include <cstddef>
#include <string>

namespace lpcal {

class FileText {
 public:
  // Reads `path` whole if it is a regular file; false (nothing read) if it is not (a pipe,
  // a device: read it as a stream). Throws InputError (the file, what failed) when a regular
  // file cannot be opened or read.
  bool Read(const std::string& path, size_t padding);
  // The same bytes from memory (a copy).
  void Assign(const std::string& text, size_t padding);

  const char* data() const { return data_; }
  size_t size() const { return size_; }

  FileText() = default;
  FileText(const FileText&) = delete;
  FileText& operator=(const FileText&) = delete;
  ~FileText() { Release(); }

 private:
  char* Allocate(size_t size, size_t padding);
  void Release();
  char* data_ = nullptr;
  size_t size_ = 0;
  size_t mapped_ = 0;  // bytes of the anonymous mapping
};

}  // namespace lpcal

#endif  // LPCAL_IO_FILE_TEXT_H_
