#include "control/core/Error.h"

namespace vrcm {

const char* toString(ErrorKind k) {
    switch (k) {
        case ErrorKind::BadInput: return "bad-input";
        case ErrorKind::Refused: return "refused";
        case ErrorKind::Fault: return "fault";
        case ErrorKind::Io: return "io";
        case ErrorKind::Network: return "network";
        case ErrorKind::Protocol: return "protocol";
    }
    return "?";
}

std::string oneLine(std::string text) {
    for (char& c : text) {
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
    }
    while (!text.empty() && text.back() == ' ') text.pop_back();
    return text;
}

}  // namespace vrcm
