#include "devices/igtl/SharedSecret.h"

#include <sys/stat.h>

#include <fstream>
#include <random>

namespace vrcm {

namespace {

constexpr std::uint32_t kRound[64] = {
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
    0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
    0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
    0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
    0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
    0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
    0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};

std::uint32_t rotr(std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }

void compress(std::uint32_t h[8], const std::uint8_t block[64]) {
    std::uint32_t w[64];
    for (int i = 0; i < 16; ++i) {
        w[i] = (std::uint32_t(block[4 * i]) << 24) | (std::uint32_t(block[4 * i + 1]) << 16) |
               (std::uint32_t(block[4 * i + 2]) << 8) | std::uint32_t(block[4 * i + 3]);
    }
    for (int i = 16; i < 64; ++i) {
        const std::uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
        const std::uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
        w[i] = w[i - 16] + s0 + w[i - 7] + s1;
    }
    std::uint32_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4], f = h[5], g = h[6], k = h[7];
    for (int i = 0; i < 64; ++i) {
        const std::uint32_t S1 = rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25);
        const std::uint32_t ch = (e & f) ^ (~e & g);
        const std::uint32_t t1 = k + S1 + ch + kRound[i] + w[i];
        const std::uint32_t S0 = rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22);
        const std::uint32_t maj = (a & b) ^ (a & c) ^ (b & c);
        const std::uint32_t t2 = S0 + maj;
        k = g;
        g = f;
        f = e;
        e = d + t1;
        d = c;
        c = b;
        b = a;
        a = t1 + t2;
    }
    h[0] += a;
    h[1] += b;
    h[2] += c;
    h[3] += d;
    h[4] += e;
    h[5] += f;
    h[6] += g;
    h[7] += k;
}

}  // namespace

std::array<std::uint8_t, 32> sha256(const std::string& data) {
    std::uint32_t h[8] = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                          0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
    const auto* p = reinterpret_cast<const std::uint8_t*>(data.data());
    const std::size_t n = data.size();
    std::size_t i = 0;
    for (; i + 64 <= n; i += 64) compress(h, p + i);
    // Padding: 0x80, zeros, the bit length as 64-bit big-endian, to a multiple of 64 bytes.
    std::uint8_t tail[128] = {0};
    const std::size_t rest = n - i;
    for (std::size_t k = 0; k < rest; ++k) tail[k] = p[i + k];
    tail[rest] = 0x80;
    const std::size_t tailLen = rest + 1 + 8 <= 64 ? 64 : 128;
    const std::uint64_t bits = static_cast<std::uint64_t>(n) * 8u;
    for (int k = 0; k < 8; ++k) tail[tailLen - 1 - static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(bits >> (8 * k));
    compress(h, tail);
    if (tailLen == 128) compress(h, tail + 64);
    std::array<std::uint8_t, 32> out{};
    for (int k = 0; k < 8; ++k) {
        out[static_cast<std::size_t>(4 * k)] = static_cast<std::uint8_t>(h[k] >> 24);
        out[static_cast<std::size_t>(4 * k + 1)] = static_cast<std::uint8_t>(h[k] >> 16);
        out[static_cast<std::size_t>(4 * k + 2)] = static_cast<std::uint8_t>(h[k] >> 8);
        out[static_cast<std::size_t>(4 * k + 3)] = static_cast<std::uint8_t>(h[k]);
    }
    return out;
}

std::array<std::uint8_t, 32> hmacSha256(const std::string& key, const std::string& message) {
    std::string k = key;
    if (k.size() > 64) {
        const auto d = sha256(k);
        k.assign(d.begin(), d.end());
    }
    k.resize(64, '\0');
    std::string inner(64, '\0'), outer(64, '\0');
    for (std::size_t i = 0; i < 64; ++i) {
        inner[i] = static_cast<char>(k[i] ^ 0x36);
        outer[i] = static_cast<char>(k[i] ^ 0x5c);
    }
    const auto ih = sha256(inner + message);
    return sha256(outer + std::string(ih.begin(), ih.end()));
}

std::string toHex(const std::array<std::uint8_t, 32>& bytes) {
    static const char* digits = "0123456789abcdef";
    std::string s;
    for (std::uint8_t b : bytes) {
        s += digits[b >> 4];
        s += digits[b & 15];
    }
    return s;
}

std::string newNonce() {
    std::random_device rd;
    static const char* digits = "0123456789abcdef";
    std::string s;
    for (int i = 0; i < 4; ++i) {
        std::uint32_t v = rd();
        for (int k = 0; k < 8; ++k) {
            s += digits[v & 15];
            v >>= 4;
        }
    }
    return s;
}

std::string authProof(const std::string& secret, const std::string& nonce) {
    return toHex(hmacSha256(secret, "vrcm-robot/1 AUTH " + nonce));
}

bool sameProof(const std::string& a, const std::string& b) {
    if (a.size() != b.size()) return false;
    unsigned char diff = 0;
    for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
    return diff == 0;
}

Result<std::string> readSecretFile(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return Error{ErrorKind::Io, path + ": cannot read the secret file"};
    if (st.st_mode & 077) {
        return Error{ErrorKind::BadInput, path + ": the secret file can be read by others (chmod 600 it)"};
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) return Error{ErrorKind::Io, path + ": cannot read the secret file"};
    std::string line;
    std::getline(in, line);
    const std::size_t b = line.find_first_not_of(" \t\r");
    const std::size_t e = line.find_last_not_of(" \t\r");
    line = b == std::string::npos ? std::string() : line.substr(b, e - b + 1);
    if (line.size() < kMinSecretLength) {
        return Error{ErrorKind::BadInput, path + ": the secret must have at least " + std::to_string(kMinSecretLength) +
                                              " characters on its first line"};
    }
    return line;
}

}  // namespace vrcm
