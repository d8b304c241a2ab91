#include "app/cli/PlotCommon.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace vrcm::cli {

bool ArgReader::next(std::string& flag) {
    if (i_ >= args_.size()) return false;
    flag = args_[i_++];
    if (flag.rfind("--", 0) != 0) throw BadArgs("unexpected argument '" + flag + "'");
    return true;
}

std::string ArgReader::value(const std::string& flag) {
    if (i_ >= args_.size()) throw BadArgs(flag + " needs a value");
    return args_[i_++];
}

unsigned long long parseUnsigned(const std::string& flag, const std::string& text) {
    if (text.empty() || text.size() > 19 || text.find_first_not_of("0123456789") != std::string::npos)
        throw BadArgs(flag + ": '" + text + "' is not a non-negative integer");
    return std::strtoull(text.c_str(), nullptr, 10);
}

long parseInteger(const std::string& flag, const std::string& text, long lo, long hi) {
    const std::string digits = !text.empty() && text[0] == '-' ? text.substr(1) : text;
    if (digits.empty() || digits.size() > 12 || digits.find_first_not_of("0123456789") != std::string::npos)
        throw BadArgs(flag + ": '" + text + "' is not an integer");
    const long v = std::strtol(text.c_str(), nullptr, 10);
    if (v < lo || v > hi)
        throw BadArgs(flag + ": " + text + " is outside [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "]");
    return v;
}

double parseNumber(const std::string& flag, const std::string& text) {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || errno != 0 || !std::isfinite(v))
        throw BadArgs(flag + ": '" + text + "' is not a finite number");
    return v;
}

bool controllerOption(const std::string& flag, ArgReader& r, RunParameters& p,
                      CalibrationMode& calibration) {
    if (flag == "--workflow") {
        const std::string v = r.value(flag);
        const auto w = workflowFromString(v);
        if (!w) throw BadArgs("--workflow: '" + v + "' is not align-move, virtual-rcm or hybrid");
        p.workflow = *w;
    } else if (flag == "--strategy") {
        const std::string v = r.value(flag);
        const auto s = strategyFromString(v);
        if (!s) throw BadArgs("--strategy: '" + v + "' is not fixed, adaptive or jacobian");
        p.strategy = *s;
    } else if (flag == "--heuristic") {
        const std::string v = r.value(flag);
        const auto h = heuristicFromString(v);
        if (!h) throw BadArgs("--heuristic: '" + v + "' is not cross or distance");
        p.heuristic = *h;
    } else if (flag == "--calibration") {
        const std::string v = r.value(flag);
        const auto c = calibrationFromString(v);
        if (!c) throw BadArgs("--calibration: '" + v + "' is not simulate or ideal");
        calibration = *c;
    } else if (flag == "--param") {
        const std::string v = r.value(flag);
        const size_t eq = v.find('=');
        if (eq == std::string::npos || eq == 0) throw BadArgs("--param: expected KEY=VALUE, got '" + v + "'");
        const std::string key = v.substr(0, eq);
        const double value = parseNumber("--param " + key, v.substr(eq + 1));
        const std::string err = setParameter(p, key, value);
        if (!err.empty()) throw BadArgs("--param " + err);
    } else {
        return false;
    }
    return true;
}

const char* controllerOptionsHelp() {
    return "  --workflow W       align-move | virtual-rcm | hybrid (default hybrid)\n"
           "  --strategy S       fixed | adaptive | jacobian (default jacobian)\n"
           "  --heuristic H      cross | distance (default cross; align-move needs cross)\n"
           "  --calibration C    simulate (default: pivot, spin and stage calibration in the\n"
           "                     simulated world first) | ideal (true tool and stage matrix)\n"
           "  --param KEY=VALUE  set a controller parameter (repeatable), e.g.\n"
           "                     --param sensing.finalSamples=500 --param fixed.incrementDeg=1;\n"
           "                     keys, ranges and defaults: docs/controller.md\n";
}

void writeFileAtomically(const std::string& path, const std::string& text) {
    const std::string tmp = path + ".tmp";
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (!f) throw BadArgs(path + ": cannot write");
        f << text;
        f.close();
        if (!f) {
            std::remove(tmp.c_str());
            throw BadArgs(path + ": cannot write");
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        throw BadArgs(path + ": cannot write");
    }
}

}  // namespace vrcm::cli
