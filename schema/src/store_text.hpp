#pragma once
// Internal to the store: the head of an SQL text for messages.
#include <string>
#include <string_view>

namespace spinshear::schema {

/// The first 60 characters of `sql` on one line ("..." when cut): what a message quotes.
inline std::string head(std::string_view sql) {
  std::string text;
  for (char c : sql) {
    if (text.size() >= 60) return text + "...";
    text += (c == '\n' || c == '\t') ? ' ' : c;
  }
  return text;
}

}  // namespace spinshear::schema
