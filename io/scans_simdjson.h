// The fast reader of `lpcal-scans/1` (io/scans_io.h): simdjson's On-Demand parser (Debian's
// libsimdjson-dev) walking the text straight into the ScansContent (io/scans_content.h).
//
// It reads only what it can read exactly as nlohmann's SAX reader (scans_io.cc) does, and
// refuses everything else, leaving the file to the SAX reader (which then gives its result or
// its message: the messages are one reader's). Refused, to the SAX reader:
//   - anything that is not well-formed JSON (simdjson's error: no position, so no message);
//   - any value whose type or range the SAX reader would refuse (a pose value that is not a
//     number, an image width that is not a whole number of pixels from 1 to 65535, a pair
//     that is not two numbers, a key given twice in one object, nesting within one level of
//     kMaxJsonDepth, text after the top-level object);
//   - any string (key or value) with an escape or a control character (the two parsers
//     unescape alike but may differ on invalid surrogates: left to one of them);
//   - a number that reads as zero with a minus sign ("-0" is nlohmann's integer 0 and
//     simdjson's -0.0), that is not finite, or that has more than 19 digits (simdjson 3.0
//     misreads some: scans_simdjson.cc, FewDigits).
// Numbers otherwise read to the same double: both parsers round the decimal text correctly
// (an integer through int64 or uint64 converts to the same nearest double). Values under keys
// the format does not know are walked and checked as the SAX reader checks them (every
// number, string and literal), not skipped unseen: On-Demand does not validate what it skips.
// test/fuzz/fuzz_scans.cc holds the two readers to this: whatever the fast reader reads, the
// SAX reader reads the same, to the bit.
#ifndef LPCAL_IO_SCANS_SIMDJSON_H_
#define LPCAL_IO_SCANS_SIMDJSON_H_

#include <cstddef>

#include "io/scans_content.h"

namespace lpcal {

// Readable bytes the text must have after its end (simdjson reads whole blocks; their values
// do not matter). At least SIMDJSON_PADDING (checked in scans_simdjson.cc).
constexpr size_t kScansTextPadding = 64;

// Reads text[0, size) (followed by kScansTextPadding readable bytes) into *out. False when
// the text is refused (the header's list); *out is then unspecified.
bool ParseScansFast(const char* text, size_t size, ScansContent* out);

}  // namespace lpcal

#endif  // LPCAL_IO_SCANS_SIMDJSON_H_
