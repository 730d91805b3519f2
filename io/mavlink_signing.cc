#include "io/mavlink_signing.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <iterator>
#include <vector>

#include <openssl/evp.h>

#include "io/error.h"

namespace flue::io::mavlink {

namespace {

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool IsHexKey(const std::string& text) {
  return text.size() == 64 &&
         std::all_of(text.begin(), text.end(), [](char c) { return HexDigit(c) >= 0; });
}

std::string Trimmed(const std::string& text) {
  const auto space = [](unsigned char c) { return std::isspace(c) != 0; };
  const auto first = std::find_if_not(text.begin(), text.end(), space);
  const auto last = std::find_if_not(text.rbegin(), text.rend(), space).base();
  return first < last ? std::string(first, last) : std::string();
}

}  // namespace

std::uint64_t SigningTimestamp(std::chrono::system_clock::time_point time) {
  // 2015-01-01 00:00:00 UTC as Unix time.
  constexpr std::chrono::seconds kEpoch2015{1420070400};
  const auto since = time.time_since_epoch() - kEpoch2015;
  const auto units = std::chrono::duration_cast<std::chrono::microseconds>(since).count() / 10;
  return units < 0 ? 0 : static_cast<std::uint64_t>(units) & 0xFFFFFFFFFFFFull;
}

std::array<std::uint8_t, 32> Sha256(const std::uint8_t* data, std::size_t size) {
  std::array<std::uint8_t, 32> digest{};
  unsigned int length = 0;
  if (EVP_Digest(data, size, digest.data(), &length, EVP_sha256(), nullptr) != 1 ||
      length != digest.size()) {
    throw Error("SHA-256 failed in OpenSSL");
  }
  return digest;
}

std::array<std::uint8_t, 6> Signature48(const SigningKey& key, const std::uint8_t* frame,
                                        std::size_t size) {
  std::vector<std::uint8_t> message(key.begin(), key.end());
  message.insert(message.end(), frame, frame + size);
  const std::array<std::uint8_t, 32> digest = Sha256(message.data(), message.size());
  std::array<std::uint8_t, 6> signature{};
  std::copy_n(digest.begin(), signature.size(), signature.begin());
  return signature;
}

SigningKey ReadSigningKey(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file + ": cannot read the signing key file");
  const std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(file + ": cannot read the signing key file");
  SigningKey key{};
  const std::string trimmed = Trimmed(content);
  if (IsHexKey(trimmed)) {
    for (std::size_t i = 0; i < key.size(); ++i)
      key[i] =
          static_cast<std::uint8_t>(HexDigit(trimmed[2 * i]) * 16 + HexDigit(trimmed[2 * i + 1]));
    return key;
  }
  if (content.size() == key.size()) {
    std::copy(content.begin(), content.end(), key.begin());
    return key;
  }
  std::string passphrase = content;
  while (!passphrase.empty() && (passphrase.back() == '\n' || passphrase.back() == '\r'))
    passphrase.pop_back();
  if (passphrase.empty())
    throw InputError(file +
                     ": the signing key file is empty (64 hex digits, 32 raw bytes or a "
                     "passphrase)");
  if (passphrase.find('\n') != std::string::npos)
    throw InputError(file +
                     ": a passphrase is one line; this file has several (64 hex digits, "
                     "32 raw bytes or a one-line passphrase)");
  return Sha256(reinterpret_cast<const std::uint8_t*>(passphrase.data()), passphrase.size());
}

}  // namespace flue::io::mavlink
