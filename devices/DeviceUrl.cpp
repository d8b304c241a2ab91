#include "devices/DeviceUrl.h"

#include <cctype>
#include <cstdlib>

#include "control/core/Text.h"

namespace vrcm {

const char* toString(DeviceRole r) { return r == DeviceRole::Tracker ? "tracker" : "robot"; }

Error deviceUrlError(DeviceRole role, const std::string& url, const std::string& why) {
    return Error{ErrorKind::BadInput, std::string(toString(role)) + " URL '" + url + "': " + why};
}

Result<DeviceUrl> splitDeviceUrl(const std::string& url, DeviceRole role) {
    auto fail = [&](const std::string& why) { return deviceUrlError(role, url, why); };
    DeviceUrl u;
    u.text = url;
    const std::size_t sep = url.find("://");
    u.scheme = url.substr(0, sep);
    if (sep == std::string::npos) return u;
    u.hasAuthority = true;
    std::string rest = url.substr(sep + 3);
    std::string query;
    if (const std::size_t q = rest.find('?'); q != std::string::npos) {
        query = rest.substr(q + 1);
        rest = rest.substr(0, q);
    }
    if (const std::size_t s = rest.find('/'); s != std::string::npos) {
        u.path = rest.substr(s + 1);
        rest = rest.substr(0, s);
    }
    std::string host = rest;
    if (const std::size_t c = rest.rfind(':'); c != std::string::npos) {
        host = rest.substr(0, c);
        const std::string p = rest.substr(c + 1);
        bool digits = !p.empty() && p.size() <= 5;
        for (char ch : p) digits = digits && std::isdigit(static_cast<unsigned char>(ch));
        const int port = digits ? std::atoi(p.c_str()) : -1;
        if (port < 1 || port > 65535) return fail("port '" + p + "' is not in 1..65535");
        u.port = port;
    }
    for (char ch : host) {
        if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '-' || ch == '_')) {
            return fail("host '" + host + "' has a character that is not allowed");
        }
    }
    u.host = host;
    std::size_t i = 0;
    while (i < query.size()) {
        std::size_t amp = query.find('&', i);
        if (amp == std::string::npos) amp = query.size();
        const std::string kv = query.substr(i, amp - i);
        i = amp + 1;
        if (kv.empty()) continue;
        const std::size_t eq = kv.find('=');
        if (eq == std::string::npos) return fail("option '" + kv + "' has no value");
        u.options[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    return u;
}

Status checkOptions(const DeviceUrl& u, DeviceRole role, const std::vector<std::string>& known) {
    for (const auto& [k, v] : u.options) {
        bool ok = false;
        for (const auto& n : known) ok = ok || n == k;
        if (ok) continue;
        std::string list;
        for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
        return Status::failure(deviceUrlError(
            role, u.text,
            "unknown option '" + k + "'" + (list.empty() ? " (it takes none)" : " (known: " + list + ")")));
    }
    return {};
}

Result<double> positiveOption(const DeviceUrl& u, DeviceRole role, const std::string& key,
                              double fallback) {
    auto it = u.options.find(key);
    if (it == u.options.end()) return fallback;
    double v = 0.0;
    if (!parseNumber(it->second, v) || !(v > 0.0)) {
        return deviceUrlError(role, u.text,
                              "option " + key + "='" + it->second + "' is not a positive number");
    }
    return v;
}

}  // namespace vrcm
