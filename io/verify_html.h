// The verify page (`lpcal verify --report V.html`): one self-contained HTML file from a
// decision of lpcal verify (io/verify_io.h), nothing from the network. Sections, each an
// element with the id given:
//   decision    holds or not, the likely cause, the reasons in words
//   tests       each test's statistic, threshold, p-value and share of the false-alarm rate
//   scans       each scan's RMS residual against its expectation (a bar each), its mean
//   parameters  how far the new scans pull each calibrated parameter, with its std under H0
//   plate       the located plate against the calibration's
#ifndef LPCAL_IO_VERIFY_HTML_H_
#define LPCAL_IO_VERIFY_HTML_H_

#include <string>

#include "io/verify_io.h"

namespace lpcal {

std::string VerifyHtml(const VerifyRecord& record);
// Atomically (io/atomic_file.h).
void WriteVerifyHtml(const VerifyRecord& record, const std::string& path);

}  // namespace lpcal

#endif  // LPCAL_IO_VERIFY_HTML_H_
