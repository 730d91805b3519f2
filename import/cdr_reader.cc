#include "import/cdr_reader.h"

#include <bit>
#include <cstring>

#include "io/error.h"

namespace flue::import {

namespace {

template <typename T>
T Swap(T v) {
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  std::memcpy(&v, b, sizeof(T));
  return v;
}

}  // namespace

CdrReader::CdrReader(std::span<const std::uint8_t> payload) {
  if (payload.size() < 4)
    throw InputError("CDR payload of " + std::to_string(payload.size()) +
                     " bytes has no encapsulation header");
  if (payload[0] != 0 || payload[1] > 1)
    throw InputError("CDR encapsulation " + std::to_string(payload[0]) + "," +
                     std::to_string(payload[1]) +
                     " is not plain XCDR1 (CDR_BE 0,0 or CDR_LE 0,1), which flue reads");
  little_ = payload[1] == 1;
  body_ = payload.subspan(4);
}

void CdrReader::Align(std::size_t n) {
  const std::size_t pad = (n - pos_ % n) % n;
  Take(pad, "alignment padding");
}

const std::uint8_t* CdrReader::Take(std::size_t n, const char* what) {
  if (n > body_.size() - pos_)
    throw InputError(std::string("CDR: ") + what + " at byte " + std::to_string(pos_) + " needs " +
                     std::to_string(n) + " bytes, the message has " +
                     std::to_string(body_.size() - pos_) + " left");
  const std::uint8_t* p = body_.data() + pos_;
  pos_ += n;
  return p;
}

std::uint8_t CdrReader::U8() { return *Take(1, "uint8"); }

std::uint32_t CdrReader::U32() {
  Align(4);
  std::uint32_t v;
  std::memcpy(&v, Take(4, "uint32"), 4);
  return little_ == (std::endian::native == std::endian::little) ? v : Swap(v);
}

double CdrReader::F64() {
  Align(8);
  std::uint64_t v;
  std::memcpy(&v, Take(8, "float64"), 8);
  if (little_ != (std::endian::native == std::endian::little)) v = Swap(v);
  return std::bit_cast<double>(v);
}

void CdrReader::F64s(double* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out[i] = F64();
}

std::string CdrReader::String() {
  const std::uint32_t n = U32();
  const std::uint8_t* p = Take(n, "string");
  if (n == 0) return {};  // some writers omit the NUL of an empty string
  if (p[n - 1] != 0)
    throw InputError("CDR: string at byte " + std::to_string(pos_ - n) + " is not NUL-terminated");
  return std::string(reinterpret_cast<const char*>(p), n - 1);
}

std::span<const std::uint8_t> CdrReader::ByteSequence() {
  const std::uint32_t n = U32();
  return {Take(n, "sequence<uint8>"), n};
}

}  // namespace flue::import
