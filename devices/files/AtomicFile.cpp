#include "devices/files/AtomicFile.h"

#include <cstdio>
#include <fstream>
#include <sstream>

namespace vrcm {

Result<std::string> readTextFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return Error{ErrorKind::Io, "cannot read " + path};
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) return Error{ErrorKind::Io, "cannot read " + path};
    return text.str();
}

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

Status writeFilesAtomically(const std::vector<std::pair<std::string, std::string>>& files) {
    std::vector<std::string> temps;
    const auto removeTemps = [&temps] {
        for (const std::string& t : temps) std::remove(t.c_str());
    };
    for (const auto& [path, bytes] : files) {
        const std::string tmp = path + ".tmp-vrcm";
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (f) temps.push_back(tmp);
        if (f) f << bytes;
        if (f) f.close();
        if (!f) {
            removeTemps();
            return Status::failure(ErrorKind::Io, "cannot write '" + path + "'");
        }
    }
    for (std::size_t i = 0; i < files.size(); ++i) {
        if (std::rename(temps[i].c_str(), files[i].first.c_str()) != 0) {
            for (std::size_t k = i; k < temps.size(); ++k) std::remove(temps[k].c_str());
            return Status::failure(ErrorKind::Io, "cannot write '" + files[i].first + "'");
        }
    }
    return Status::success();
}

}  // namespace vrcm
