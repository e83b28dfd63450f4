// Helpers shared by the PLY and OFF pre-checks (ply_check.cpp, mesh_format_check.cpp): numbers,
// places and quotes for their messages. Not for use elsewhere.
#pragma once

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <istream>
#include <string>

namespace relrad::detail {

/// A whole number of at most 18 digits, no sign.
inline bool is_count(const std::string& text) {
  return !text.empty() && text.size() <= 18 &&
         std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); });
}

/// The first byte at or after `offset` that is not white space; the size when there is none.
inline std::size_t skip_space(const std::string& bytes, std::size_t offset) {
  return std::min(bytes.find_first_not_of(" \t\r\n\v\f", offset), bytes.size());
}

/// The stream's read position as a byte offset: SIZE_MAX (tellg's -1) once it has failed.
inline std::size_t stream_offset(std::istream& in) {
  return static_cast<std::size_t>(static_cast<std::streamoff>(in.tellg()));
}

/// The 1-based line number, as text, of the first byte at or after `offset` that is not white
/// space: the line of the word a read from there takes.
inline std::string line_of(const std::string& bytes, std::size_t offset) {
  offset = skip_space(bytes, offset);
  return std::to_string(
      1 + std::count(bytes.begin(), bytes.begin() + std::min(offset, bytes.size()), '\n'));
}

/// The text from `from` (whitespace skipped) to `to` or the end of its line, at most 40
/// characters, to quote in messages.
inline std::string excerpt(const std::string& bytes, std::size_t from, std::size_t to) {
  from = skip_space(bytes, from);
  to = std::min({to, bytes.find_first_of("\r\n", from), bytes.size()});
  return bytes.substr(from, std::min<std::size_t>(to > from ? to - from : 0, 40));
}

/// The word (up to white space, at most 40 characters) at or after `offset`.
inline std::string word_at(const std::string& bytes, std::size_t offset) {
  offset = skip_space(bytes, offset);
  return excerpt(bytes, offset, bytes.find_first_of(" \t\r\n\v\f", offset));
}

}  // namespace relrad::detail
