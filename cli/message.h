// cli/message.h — text from a user's files made fit for a one-line message.
//
// Every error is one line on stderr (cli/SCHEMA.md). A value quoted in it
// (a job kind, an unknown key, a CSV field, a path) can be anything the
// file holds: megabytes, control characters, bytes that are not UTF-8. These
// functions bound and escape such text, so a message stays one short,
// printable line whatever the input.
#ifndef STICKSLIP_CLI_MESSAGE_H_
#define STICKSLIP_CLI_MESSAGE_H_

#include <cstddef>
#include <string>
#include <string_view>

namespace stickslip::cli {

// Characters of a quoted value shown in a message (Printable's default).
inline constexpr size_t kQuotedChars = 60;
// Bytes of a whole message line (MessageLine): longer lines are cut.
inline constexpr size_t kMessageBytes = 600;

// `text` with every byte that would not print as itself escaped: control
// characters (\n, \r, \t as such, the others as \xNN), DEL and every byte
// that is not part of a well-formed UTF-8 sequence as \xNN, a backslash as
// itself. Well-formed UTF-8 (é, μ, …) is kept. If the result would exceed
// `max_chars` characters (a UTF-8 sequence or an escape counts as one), it
// is cut there and "…" appended. Plain short ASCII comes back unchanged.
std::string Printable(std::string_view text, size_t max_chars = kQuotedChars);

// "\"" + Printable(text, max_chars) + "\"".
std::string Quoted(std::string_view text, size_t max_chars = kQuotedChars);

// The final form of a message: newlines and tabs become spaces, other
// control bytes and malformed UTF-8 are escaped as by Printable, and text
// beyond kMessageBytes bytes is cut (at a character boundary) with "…".
std::string MessageLine(std::string_view text);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_MESSAGE_H_
