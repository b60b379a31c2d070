#include "message.h"

#include <cstdio>

namespace stickslip::cli {

namespace {

constexpr const char* kEllipsis = "\xE2\x80\xA6";  // U+2026 "…"

// Length of the well-formed UTF-8 sequence starting at text[i] (2..4), or 0
// if there is none (RFC 3629: no overlong forms, no surrogates, <= U+10FFFF).
size_t Utf8SequenceLength(std::string_view text, size_t i) {
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char b0 = byte(i);
  size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the second byte
  if (b0 >= 0xC2 && b0 <= 0xDF) {
    n = 2;
  } else if (b0 >= 0xE0 && b0 <= 0xEF) {
    n = 3;
    if (b0 == 0xE0) lo = 0xA0;
    if (b0 == 0xED) hi = 0x9F;
  } else if (b0 >= 0xF0 && b0 <= 0xF4) {
    n = 4;
    if (b0 == 0xF0) lo = 0x90;
    if (b0 == 0xF4) hi = 0x8F;
  } else {
    return 0;
  }
  if (i + n > text.size()) return 0;
  if (byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (size_t k = 2; k < n; ++k) {
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  }
  return n;
}

std::string Hex(unsigned char b) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "\\x%02X", b);
  return buffer;
}

// Appends the printable form of the character at text[*i] to *out and
// advances *i past it. `spaces` turns newlines and tabs into spaces.
void AppendCharacter(std::string_view text, size_t* i, bool spaces, std::string* out) {
  const unsigned char b = static_cast<unsigned char>(text[*i]);
  const size_t n = b >= 0x80 ? Utf8SequenceLength(text, *i) : 0;
  if (n > 0) {
    out->append(text.substr(*i, n));
    *i += n;
    return;
  }
  ++*i;
  if (b >= 0x20 && b < 0x7F) {
    out->push_back(static_cast<char>(b));
  } else if (b == '\n' || b == '\r' || b == '\t') {
    out->append(spaces ? " " : b == '\n' ? "\\n" : b == '\r' ? "\\r" : "\\t");
  } else {
    out->append(Hex(b));
  }
}

// `text` escaped by AppendCharacter, cut with "…" where it would exceed
// `max_chars` characters or `max_bytes` bytes.
std::string Escaped(std::string_view text, bool spaces, size_t max_chars, size_t max_bytes) {
  std::string out;
  for (size_t i = 0, chars = 0; i < text.size(); ++chars) {
    const size_t before = out.size();
    AppendCharacter(text, &i, spaces, &out);
    if (chars == max_chars || out.size() > max_bytes) {
      out.resize(before);
      return out + kEllipsis;
    }
  }
  return out;
}

}  // namespace

std::string Printable(std::string_view text, size_t max_chars) {
  return Escaped(text, /*spaces=*/false, max_chars, std::string::npos);
}

std::string Quoted(std::string_view text, size_t max_chars) {
  return "\"" + Printable(text, max_chars) + "\"";
}

std::string MessageLine(std::string_view text) {
  return Escaped(text, /*spaces=*/true, std::string::npos, kMessageBytes);
}

}  // namespace stickslip::cli
