#include "io/file_text.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <new>

#include "io/input_error.h"

namespace lpcal {

char* FileText::Allocate(size_t size, size_t padding) {
  Release();
  const size_t page = static_cast<size_t>(sysconf(_SC_PAGESIZE));
  mapped_ = (size + padding + page - 1) / page * page;
  void* p = mmap(nullptr, mapped_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) {
    mapped_ = 0;
    throw std::bad_alloc();
  }
  // Only a request: where the kernel gives no huge pages the memory is the same, in 4 kB pages.
  madvise(p, mapped_, MADV_HUGEPAGE);
  data_ = static_cast<char*>(p);  // zero-filled: the padding is zeros
  size_ = size;
  return data_;
}

void FileText::Release() {
  if (data_ != nullptr) munmap(data_, mapped_);
  data_ = nullptr;
  size_ = mapped_ = 0;
}

bool FileText::Read(const std::string& path, size_t padding) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    throw InputError(path, "", std::string("cannot be opened (") + std::strerror(errno) + ")");
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    close(fd);
    return false;
  }
  char* out = Allocate(static_cast<size_t>(st.st_size), padding);
  size_t got = 0;
  while (got < size_) {
    const ssize_t n = read(fd, out + got, size_ - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      close(fd);
      Release();
      throw InputError(path, "", std::string("cannot be read (") + std::strerror(error) + ")");
    }
    if (n == 0) break;  // shorter than its size said (truncated meanwhile): what is there
    got += static_cast<size_t>(n);
  }
  close(fd);
  size_ = got;
  return true;
}

void FileText::Assign(const std::string& text, size_t padding) {
  std::memcpy(Allocate(text.size(), padding), text.data(), text.size());
}

}  // namespace lpcal
