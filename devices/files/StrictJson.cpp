// Strict JSON input (StrictJson.h): nlohmann's SAX parser (iterative, never recursive) feeds a
// DOM builder of our own that counts the nesting and looks for duplicate keys before it adds a
// value, so nothing deep or ambiguous is ever built.
#include "devices/files/StrictJson.h"

#include <algorithm>
#include <cstdio>
#include <vector>

#include "control/core/Text.h"

namespace vrcm {

namespace {

using Json = StrictJsonValue;

// Bytes a message may quote: printable ASCII as is, everything else as \xNN, at most `max`.
std::string printable(const std::string& raw, std::size_t max = 40) {
    std::string s;
    for (std::size_t i = 0; i < raw.size(); ++i) {
        if (s.size() >= max) {
            s += "...";
            break;
        }
        const unsigned char c = static_cast<unsigned char>(raw[i]);
        if (c >= 0x20 && c < 0x7f) {
            s += static_cast<char>(c);
        } else {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02X", c);
            s += buf;
        }
    }
    return s;
}

bool plainKey(const std::string& key) {
    if (key.empty() || key.size() > 64) return false;
    return std::all_of(key.begin(), key.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    });
}

// Line and column of a byte offset, and the last key before it (to name the field even when
// the JSON itself is malformed, e.g. a bare NaN).
std::string locate(const std::string& text, std::size_t byte) {
    byte = std::min(byte, text.size());
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i + 1 < byte; ++i) {
        if (text[i] == '\n') {
            ++line;
            col = 1;
        } else {
            ++col;
        }
    }
    std::string near;
    const std::size_t colon = text.rfind(':', byte > 0 ? byte - 1 : 0);
    if (colon != std::string::npos) {
        std::size_t e = text.rfind('"', colon);
        if (e != std::string::npos && e > 0) {
            std::size_t b = text.rfind('"', e - 1);
            if (b != std::string::npos) near = text.substr(b + 1, e - b - 1);
        }
    }
    std::string s = "line " + std::to_string(line) + ", column " + std::to_string(col);
    if (!near.empty() && near.size() < 64) s += " (after key \"" + printable(near) + "\")";
    return s;
}

// Builds the DOM from SAX events, refusing depth and duplicate keys as they come.
class StrictBuilder {
public:
    using number_integer_t = Json::number_integer_t;
    using number_unsigned_t = Json::number_unsigned_t;
    using number_float_t = Json::number_float_t;
    using string_t = Json::string_t;
    using binary_t = Json::binary_t;

    explicit StrictBuilder(int maxDepth) : maxDepth_(maxDepth) {}

    bool null() { return put(Json(nullptr)); }
    bool boolean(bool v) { return put(Json(v)); }
    bool number_integer(number_integer_t v) { return put(Json(v)); }
    bool number_unsigned(number_unsigned_t v) { return put(Json(v)); }
    bool number_float(number_float_t v, const string_t&) { return put(Json(v)); }
    bool string(string_t& v) { return put(Json(std::move(v))); }
    bool binary(binary_t& v) { return put(Json::binary(std::move(v))); }

    bool start_object(std::size_t) { return open(Json::object()); }
    bool start_array(std::size_t) { return open(Json::array()); }
    bool end_object() { return close(); }
    bool end_array() { return close(); }

    bool key(string_t& k) {
        Frame& f = stack_.back();
        if (f.value->contains(k)) {
            error_ = jsonPathJoin(path(), k) + ": key given twice (each key may appear once in an object)";
            return false;
        }
        f.key = std::move(k);
        return true;
    }

    bool parse_error(std::size_t position, const std::string& lastToken, const nlohmann::detail::exception& ex) {
        parseErrorAt_ = position;
        std::string what = ex.what();
        // "[json.exception.parse_error.101] parse error at line 1, column 5: syntax error while
        // parsing value - invalid literal; last read: 'NaN'" -> from "syntax error" on, with the
        // token quoted printably (it may hold any byte).
        const std::size_t syn = what.find("error while parsing");
        if (syn != std::string::npos) {
            what = what.substr(syn);
            const std::size_t last = what.find("; last read:");
            if (last != std::string::npos) what = what.substr(0, last) + "; last read: '" + printable(lastToken) + "'";
        } else if (const std::size_t br = what.find("] "); br != std::string::npos) {
            what = what.substr(br + 2);  // e.g. 406: number overflow parsing '1e999'
            const std::size_t q = what.find('\'');
            if (q != std::string::npos) what = what.substr(0, q) + "'" + printable(lastToken) + "'";
        }
        parseError_ = what;
        return false;
    }

    bool failedOnContent() const { return !error_.empty(); }
    const std::string& contentError() const { return error_; }
    bool failedOnSyntax() const { return !parseError_.empty(); }
    const std::string& syntaxError() const { return parseError_; }
    std::size_t syntaxErrorAt() const { return parseErrorAt_; }
    Json take() { return std::move(root_); }

private:
    struct Frame {
        Json* value;      // the object or array being filled
        std::string key;  // objects: the key of the next value
    };

    std::string path() const {
        std::string p;
        for (std::size_t i = 0; i + 1 < stack_.size(); ++i) {
            const Frame& f = stack_[i];
            p = f.value->is_object() ? jsonPathJoin(p, f.key) : jsonPathIndex(p, f.value->size() - 1);
        }
        return p;
    }

    // Where the next value goes: the root, the current object's key, or the current array's end.
    Json* slot(Json v) {
        if (stack_.empty()) {
            root_ = std::move(v);
            return &root_;
        }
        Frame& f = stack_.back();
        if (f.value->is_object()) {
            Json& ref = (*f.value)[f.key];
            ref = std::move(v);
            return &ref;
        }
        f.value->push_back(std::move(v));
        return &f.value->back();
    }

    bool put(Json v) {
        slot(std::move(v));
        return true;
    }

    bool open(Json container) {
        if (static_cast<int>(stack_.size()) >= maxDepth_) {
            std::string where = path();
            if (!stack_.empty()) {
                const Frame& f = stack_.back();
                where = f.value->is_object() ? jsonPathJoin(where, f.key) : jsonPathIndex(where, f.value->size());
            }
            error_ = (where.empty() ? std::string("(top level)") : where) + ": nested deeper than " +
                     std::to_string(maxDepth_) + " levels";
            return false;
        }
        Json* p = slot(std::move(container));
        stack_.push_back(Frame{p, {}});
        return true;
    }

    bool close() {
        stack_.pop_back();
        return true;
    }

    int maxDepth_;
    Json root_;
    std::vector<Frame> stack_;
    std::string error_;
    std::string parseError_;
    std::size_t parseErrorAt_ = 0;
};

}  // namespace

std::string jsonPathJoin(const std::string& parent, const std::string& key) {
    if (plainKey(key)) return parent.empty() ? key : parent + "." + key;
    return parent + "[\"" + printable(key) + "\"]";
}

std::string jsonPathIndex(const std::string& parent, std::size_t index) {
    return parent + "[" + std::to_string(index) + "]";
}

Result<StrictJsonValue> parseStrictJson(const std::string& text, const std::string& origin,
                                        const JsonLimits& limits) {
    auto bad = [&](const std::string& what) { return Error{ErrorKind::BadInput, origin + ": " + what}; };
    if (text.size() > limits.maxBytes) {
        return bad("the file is " + std::to_string(text.size()) + " bytes, more than the limit of " +
                   std::to_string(limits.maxBytes));
    }
    const std::size_t nul = text.find('\0');
    if (nul != std::string::npos) return bad("a NUL byte at " + locate(text, nul + 1) + " (JSON text holds none)");
    StrictBuilder b(limits.maxDepth);
    const bool ok = Json::sax_parse(text, &b, Json::input_format_t::json, /*strict=*/true);
    if (b.failedOnContent()) return bad(b.contentError());
    if (b.failedOnSyntax() || !ok) {
        const std::string what = b.failedOnSyntax() ? b.syntaxError() : std::string("unreadable");
        if (what.rfind("number overflow", 0) == 0) return bad("malformed JSON: " + what);
        return bad("malformed JSON at " + locate(text, b.syntaxErrorAt()) + ": " + what);
    }
    return b.take();
}

}  // namespace vrcm
