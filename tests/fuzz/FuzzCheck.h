#pragma once
// What every fuzz target asserts beyond "no crash": refusals are BadInput or Protocol Errors of
// exactly one line. A violated expectation aborts, which libFuzzer (and the corpus replay in
// the normal suite) reports with the input that caused it.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "control/core/Error.h"

namespace vrcm::fuzz {

[[noreturn]] inline void fail(const std::string& what) {
    std::fprintf(stderr, "fuzz expectation failed: %s\n", what.c_str());
    std::abort();
}

inline void expect(bool ok, const std::string& what) {
    if (!ok) fail(what);
}

inline void expectOneLineRefusal(const Error& e) {
    expect(e.kind == ErrorKind::BadInput || e.kind == ErrorKind::Protocol,
           std::string("refusal of kind ") + toString(e.kind) + ": " + e.message);
    expect(!e.message.empty(), "empty refusal");
    for (char c : e.message)
        expect(c != '\n' && c != '\r' && c != '\0', "refusal spans more than one line: " + e.message);
}

}  // namespace vrcm::fuzz
