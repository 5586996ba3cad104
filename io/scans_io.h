// Reader and writer of `lpcal-scans/1` (docs/formats.md).
//
// The reader takes the whole file into memory and walks it with simdjson's On-Demand parser
// (io/scans_simdjson.h: the 47 MB of a full-density calibration in 0.46 s against the SAX
// reader's 0.80 s in lpcal bench --single, docs/benchmarks.md "Reading"); a file it refuses (any
// defect, and the few forms it does not read exactly as the SAX reader does) is read again by
// nlohmann::json's SAX interface, which gives its result or its message. Neither builds a
// document tree: memory is the file's bytes and its points. A pipe is streamed through the SAX
// reader. Every defect is an InputError naming the file, the scan (index and id), the row and
// column or JSON key, and what is wrong; nothing is skipped silently.
#ifndef LPCAL_IO_SCANS_IO_H_
#define LPCAL_IO_SCANS_IO_H_

#include <ostream>
#include <string>
#include <vector>

#include "model/scan_set.h"

namespace lpcal {

constexpr const char* kScansFormat = "lpcal-scans/1";

// Throws InputError.
ScanSet ReadScans(const std::string& path);
// `name` is used in messages only.
ScanSet ParseScans(const std::string& text, const std::string& name);
// nlohmann's SAX reader alone: the reference the fast reader is held to (test/fuzz/fuzz_scans.cc).
ScanSet ParseScansSax(const std::string& text, const std::string& name);

// The robot poses of `scans` as each other convention with as many numbers per pose reads
// the numbers the file gave (Scan::pose_numbers): only readings whose rotations differ from
// the stated convention's (beyond 1e-9 in some entry of some pose), conventions that read
// them alike merged into one; only conventions under which every pose passes its checks and
// the file its unit check (a reading the reader would refuse is no candidate). Empty when
// the scans hold no pose numbers. For the check of a mislabelled convention
// (solver/pose_readings.h).
std::vector<PoseReading> OtherPoseReadings(const ScanSet& scans);

void WriteScans(const ScanSet& scans, std::ostream& out);
// Atomically (io/atomic_file.h).
void WriteScansFile(const ScanSet& scans, const std::string& path);

}  // namespace lpcal

#endif  // LPCAL_IO_SCANS_IO_H_
