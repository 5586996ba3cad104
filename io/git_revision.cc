// The revision a result records (io/result_io.h, LpcalGitRevision): the header is written at
// every build by cmake/GitRevision.cmake, so it is the tree's revision at the last build,
// not at the last configure.
#include "io/git_revision.h"  // generated: build/io/generated/io/git_revision.h

#include "io/result_io.h"

namespace lpcal {

const char* LpcalGitRevision() { return LPCAL_GIT_REVISION; }

}  // namespace lpcal
