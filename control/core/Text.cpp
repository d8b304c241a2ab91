#include "control/core/Text.h"

#include <charconv>
#include <cstdarg>
#include <cstdio>
#include <cmath>
#include <sstream>
#include <system_error>

namespace vrcm {

std::string shortest(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

std::string shortest(const std::vector<double>& v, char separator) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (i) s += separator;
        s += shortest(v[i]);
    }
    return s;
}

std::string format(const char* f, ...) {
    va_list a;
    va_start(a, f);
    va_list b;
    va_copy(b, a);
    const int n = std::vsnprintf(nullptr, 0, f, a);
    va_end(a);
    std::string s;
    if (n > 0) {
        s.resize(static_cast<std::size_t>(n) + 1);
        std::vsnprintf(s.data(), s.size(), f, b);
        s.resize(static_cast<std::size_t>(n));
    }
    va_end(b);
    return s;
}

std::string fixed(double v, int decimals) {
    std::ostringstream os;
    os.precision(decimals);
    os << std::fixed << v;
    return os.str();
}

std::string significant(double v, int digits) {
    std::ostringstream os;
    os.precision(digits);
    os << v;
    return os.str();
}

bool parseNumber(const std::string& text, double& out) {
    const char* b = text.data();
    const char* e = b + text.size();
    if (b != e && *b == '+') ++b;  // from_chars refuses a leading '+'
    const auto r = std::from_chars(b, e, out);
    return r.ec == std::errc() && r.ptr == e && b != e && std::isfinite(out);
}

bool parseNumbers(const std::string& text, std::vector<double>& out) {
    out.clear();
    std::size_t i = 0;
    const std::size_t n = text.size();
    while (i < n) {
        while (i < n && (text[i] == ' ' || text[i] == '\t')) ++i;
        if (i >= n) break;
        std::size_t j = i;
        while (j < n && text[j] != ' ' && text[j] != '\t') ++j;
        double v = 0.0;
        if (!parseNumber(text.substr(i, j - i), v)) return false;
        out.push_back(v);
        i = j;
    }
    return true;
}

}  // namespace vrcm
