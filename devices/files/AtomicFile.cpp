#include "devices/files/AtomicFile.h"

#include <cstdio>
#include <fstream>

namespace vrcm {

Status writeFileAtomically(const std::string& path, const std::string& bytes) {
    const std::string tmp = path + ".tmp-vrcm";
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (!f) return Status::failure(ErrorKind::Io, "cannot write '" + path + "'");
        f << bytes;
        f.close();
        if (!f) {
            std::remove(tmp.c_str());
            return Status::failure(ErrorKind::Io, "cannot write '" + path + "'");
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        return Status::failure(ErrorKind::Io, "cannot write '" + path + "'");
    }
    return Status::success();
}

}  // namespace vrcm
