#pragma once
// The one error type of the station. Every bad input, refusal and fault is an Error: a kind the
// caller can act on and one line of text naming what is wrong (the file and field, the URL, the
// device, the parameter) and why. Three carriers, one content:
//   Status     a call that may fail and returns nothing else (a lifecycle request, a save);
//   Result<T>  a call that returns a T or the Error;
//   Failure    the exception thrown where no value can be returned (a constructor, a parser
//              deep in a file): catch it, read error(), never parse what().
// The kinds follow ros2_control's distinction between a FAILURE the caller may retry and an
// ERROR it must recover from:
//   BadInput  the input is unusable (file, field, option, parameter): fix the input;
//   Refused   valid input, but not now (device state, busy, a limit): may be retried later;
//   Fault     a device or link failed: recover through reset / reconnect;
//   Io        a file could not be read or written;
//   Network   a connection could not be made or was lost;
//   Protocol  a peer sent something that breaks the protocol (framing, CRC, grammar).
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace vrcm {

enum class ErrorKind { BadInput, Refused, Fault, Io, Network, Protocol };
const char* toString(ErrorKind k);

struct Error {
    ErrorKind kind = ErrorKind::BadInput;
    std::string message;  // one line, no trailing newline
    // A fault or a network or protocol failure: the device is unusable until it recovers.
    bool isFault() const {
        return kind == ErrorKind::Fault || kind == ErrorKind::Network || kind == ErrorKind::Protocol;
    }
};

// One line: newlines and other control characters become spaces (a message may quote a key
// or a peer's text that contains them).
std::string oneLine(std::string text);

class Failure : public std::runtime_error {
public:
    Failure(ErrorKind kind, const std::string& message)
        : std::runtime_error(oneLine(message)), error_{kind, oneLine(message)} {}
    explicit Failure(Error e) : Failure(e.kind, e.message) {}
    ErrorKind kind() const { return error_.kind; }
    const Error& error() const { return error_; }

private:
    Error error_;
};

class [[nodiscard]] Status {
public:
    Status() = default;  // success
    static Status success() { return {}; }
    static Status failure(ErrorKind kind, std::string message) {
        Status s;
        s.ok_ = false;
        s.error_ = {kind, oneLine(std::move(message))};
        return s;
    }
    static Status failure(Error e) { return failure(e.kind, std::move(e.message)); }
    static Status badInput(std::string m) { return failure(ErrorKind::BadInput, std::move(m)); }
    static Status refused(std::string m) { return failure(ErrorKind::Refused, std::move(m)); }
    static Status fault(std::string m) { return failure(ErrorKind::Fault, std::move(m)); }

    bool ok() const { return ok_; }
    explicit operator bool() const { return ok_; }
    // Meaningful only when !ok().
    const Error& error() const { return error_; }
    ErrorKind kind() const { return error_.kind; }
    const std::string& message() const { return error_.message; }
    // Throws Failure when !ok().
    void orThrow() const {
        if (!ok_) throw Failure(error_);
    }

private:
    bool ok_ = true;
    Error error_;
};

template <class T>
class [[nodiscard]] Result {
public:
    Result(T value) : v_(std::move(value)) {}  // NOLINT: implicit by design
    Result(Error e) : v_(Error{e.kind, oneLine(std::move(e.message))}) {}  // NOLINT
    Result(const Status& s) : v_(s.error()) {}  // NOLINT: only from a failed Status
    static Result failure(ErrorKind kind, std::string message) { return Error{kind, std::move(message)}; }

    bool ok() const { return std::holds_alternative<T>(v_); }
    explicit operator bool() const { return ok(); }
    const T& value() const& {
        if (!ok()) throw Failure(error());
        return std::get<T>(v_);
    }
    T& value() & {
        if (!ok()) throw Failure(error());
        return std::get<T>(v_);
    }
    T&& value() && {
        if (!ok()) throw Failure(error());
        return std::get<T>(std::move(v_));
    }
    const T& operator*() const& { return value(); }
    T& operator*() & { return value(); }
    const T* operator->() const { return &value(); }
    T* operator->() { return &value(); }
    const Error& error() const { return std::get<Error>(v_); }
    const std::string& message() const { return error().message; }
    Status status() const { return ok() ? Status::success() : Status::failure(error()); }

private:
    std::variant<T, Error> v_;
};

}  // namespace vrcm
