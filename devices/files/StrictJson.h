#pragma once
// The one way every file of the station (scenario, calibration, plan) turns JSON text into a
// value: strict, bounded and refusing with one line. Before any value is used it refuses
//   - text larger than JsonLimits::maxBytes,
//   - a NUL byte anywhere (nlohmann's lexer would end the input there and ignore the rest),
//   - malformed JSON, trailing text, a number too large for a double (at line and column),
//   - nesting deeper than JsonLimits::maxDepth (checked in the SAX pass, before any value is
//     built: a hostile file 80,000 levels deep costs no recursion anywhere),
//   - a key given twice in one object (the reader would otherwise keep one silently),
// each as a BadInput Error "ORIGIN: PATH: what" naming the field path (keys that are not
// plain words are quoted as JSON, so a key holding a newline is shown escaped, never raw).
#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

#include "control/core/Error.h"

namespace vrcm {

using StrictJsonValue = nlohmann::ordered_json;

struct JsonLimits {
    std::size_t maxBytes = 4u << 20;  // 4 MiB: far above any file the station writes
    int maxDepth = 32;                // objects and arrays nested; the deepest file uses 6
};

Result<StrictJsonValue> parseStrictJson(const std::string& text, const std::string& origin,
                                        const JsonLimits& limits = {});

// A field path for messages: `parent.key`, or `parent["key"]` (JSON-escaped) when the key is
// not made of letters, digits, '_' and '-' only. An empty parent gives the key alone.
std::string jsonPathJoin(const std::string& parent, const std::string& key);
// `parent[i]`.
std::string jsonPathIndex(const std::string& parent, std::size_t index);

}  // namespace vrcm
