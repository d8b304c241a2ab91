// libFuzzer target: the robot protocol's text (devices/igtl/IgtlRobotProtocol.h): command
// parsing, and the replies and state reports a robot sends. A command that parses prints back
// to text that parses to the same command; a malformed reply is a Protocol Failure.
#include <cstddef>
#include <cstdint>
#include <string>

#include "devices/igtl/IgtlRobotProtocol.h"
#include "devices/igtl/IgtlWire.h"
#include "tests/fuzz/FuzzCheck.h"

using namespace vrcm;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const Result<robotproto::Command> c = robotproto::parseCommand(text);
    if (c) {
        const Result<robotproto::Command> c2 = robotproto::parseCommand(robotproto::formatCommand(*c));
        fuzz::expect(c2.ok(), "a parsed command does not print back: " + (c2.ok() ? std::string() : c2.message()));
        fuzz::expect(c2->verb == c->verb && c2->args == c->args && c2->text == c->text,
                     "a parsed command prints back to another one");
    } else {
        fuzz::expect(c.error().kind == ErrorKind::BadInput, "a refused command that is not BadInput");
        fuzz::expectOneLineRefusal(c.error());
    }
    // The same bytes as a robot's reply: code from the first byte, error name and text split
    // at the first NUL.
    IgtlStatus st;
    st.code = size > 0 ? data[0] % 24 : 1;
    const std::string rest = size > 0 ? text.substr(1) : text;
    const std::size_t cut = rest.find('\0');
    st.errorName = rest.substr(0, std::min<std::size_t>(cut, 20));
    st.text = cut == std::string::npos ? std::string() : rest.substr(cut + 1);
    try {
        const robotproto::Reply r = robotproto::decodeReply(st);
        (void)robotproto::encodeReply(r);
    } catch (const Failure& f) {
        fuzz::expectOneLineRefusal(f.error());
    }
    try {
        (void)robotproto::decodeState(st);
    } catch (const Failure& f) {
        fuzz::expectOneLineRefusal(f.error());
    }
    for (const char* prefix : {"CMD_", "ACK_", "RES_"}) (void)robotproto::idFrom(text.substr(0, 40), prefix);
    return 0;
}
