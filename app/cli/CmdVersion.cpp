#include <cstdio>

#include "app/Version.h"
#include "app/cli/Commands.h"

namespace vrcm::cli {

int cmdVersion(const Args&) {
    std::printf("vrcm %s\n", VRCM_VERSION);
    return 0;
}

}  // namespace vrcm::cli
