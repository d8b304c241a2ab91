#pragma once
// One CSV field as RFC 4180 writes it: quoted (with inner quotes doubled) only when it holds a
// comma, a quote or a line break. Every CSV the station writes quotes its text fields with this.

#include <string>

namespace vrcm {

inline std::string csvField(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + '"';
}

}  // namespace vrcm
