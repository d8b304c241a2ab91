#pragma once
// The robot protocol's shared secret (docs/robot-protocol.md, "Security"): a robot server
// reachable beyond this machine answers HELLO with a fresh nonce and executes nothing until
// the controller proves it knows the secret with AUTH <HMAC-SHA256(secret, "vrcm-robot/1 AUTH "
// + nonce)>, 64 hex digits. The secret itself never crosses the network, and a recorded proof
// is worth nothing for another nonce. SHA-256 is FIPS 180-4, HMAC RFC 2104 (checked against
// their published test vectors in tests/devices/igtl/NetworkHardeningTest.cpp).
#include <array>
#include <cstdint>
#include <string>

#include "control/core/Error.h"

namespace vrcm {

std::array<std::uint8_t, 32> sha256(const std::string& data);
std::array<std::uint8_t, 32> hmacSha256(const std::string& key, const std::string& message);
std::string toHex(const std::array<std::uint8_t, 32>& bytes);

// 32 hex digits from the system's random source.
std::string newNonce();
// The proof a controller sends for `nonce` (64 lower-case hex digits).
std::string authProof(const std::string& secret, const std::string& nonce);
// Compares in time independent of where the texts differ.
bool sameProof(const std::string& a, const std::string& b);

// The secret in a file: its first line, surrounding blanks removed, at least 16 characters.
// Refused (BadInput naming the file) when the file can be read by group or others (as ssh
// refuses a private key), is empty, or is too short; Io when it cannot be read.
constexpr std::size_t kMinSecretLength = 16;
Result<std::string> readSecretFile(const std::string& path);

}  // namespace vrcm
