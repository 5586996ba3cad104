// lpcal: one-step intrinsic + hand-eye calibration of a robot-mounted laser profilometer.
#include <glog/logging.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#if defined(__linux__)
#include <sys/mman.h>
#endif

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "io/input_error.h"
#include "tools/args.h"
#include "tools/commands.h"

namespace {

// Freed memory kept in the process, and the heap in transparent huge pages (glibc, Linux).
//
// By default glibc hands a block above its mmap threshold (dynamic, at most 32 MiB) back to
// the kernel when it is freed, and trims the heap's top above the trim threshold; a
// full-density calibration allocates and frees arrays of one number per point (4.2 M points:
// 17-34 MB) in every pass, so each pass faulted their pages in again, and on the 2-core VM
// this is built on a first touch of a 4 kB page costs ~10 us. With both thresholds at
// 1 GiB the heap keeps what it was given, so each page faults once. Then the heap's first
// kHugeHeap bytes are claimed by one block freed at once (untouched: no memory is used until
// it is written) and advised for transparent huge pages (Linux' "madvise" mode, as
// io/file_text.h does for the scans' bytes), so that the heap faults in 2 MB pages there.
// Measured on the README's full-density detection-only simulation (docs/benchmarks.md,
// "Page faults"): 122,000 minor faults before, 64,000 with the thresholds, ~1,500 with the
// huge-page heap, the same result to the bit each way. Memory is
// returned when the command ends. Where THP is off the advice does nothing; under
// AddressSanitizer (scripts/test-sanitizers.sh), whose allocator is its own, nothing is done.
void KeepHeapInHugePages() {
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
  constexpr int kThreshold = 1 << 30;
  mallopt(M_MMAP_THRESHOLD, kThreshold);
  mallopt(M_TRIM_THRESHOLD, kThreshold);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr size_t kHugeHeap = size_t{768} << 20;  // below kThreshold: from the heap
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  void* block = std::malloc(kHugeHeap);
  if (block == nullptr) return;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(block) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(block) + kHugeHeap) & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  std::free(block);
#endif
#endif
}

}  // namespace

int main(int argc, char** argv) {
  KeepHeapInHugePages();
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = 1;  // warnings and above
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help")) {
    std::fputs(lpcal::UsageText().c_str(), argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::printf("lpcal %s\n", lpcal::LpcalVersionString());
    return 0;
  }
  const std::string command = argv[1];
  try {
    const lpcal::Command* c = lpcal::FindCommand(command);
    if (c) return c->run(argc - 2, argv + 2);
    std::fprintf(stderr, "lpcal: unknown command '%s'\n\n%s", command.c_str(),
                 lpcal::UsageText().c_str());
    return 2;
  } catch (const lpcal::UsageError& e) {
    std::fprintf(stderr, "lpcal %s: %s\n", command.c_str(), e.what());
    return 2;
  } catch (const lpcal::InputError& e) {
    std::fprintf(stderr, "lpcal %s: error: %s\n", command.c_str(), e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "lpcal %s: error: out of memory\n", command.c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lpcal %s: error: %s\n", command.c_str(), e.what());
    return 2;
  }
}
