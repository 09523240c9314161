// Names of parameterised tests that read as what they check: a case's text ("--mu -0.1") made
// into a GoogleTest name ("mu_minus0_1"), a parameter with its name, and the name generator of
// cases that carry one, for INSTANTIATE_TEST_SUITE_P.
#pragma once

#include <cctype>
#include <ostream>
#include <string>
#include <string_view>

namespace spinshear::test_support {

// Letters and digits kept, every other run of characters one '_', a minus sign before a digit
// "minus" and an empty quoted value '' "empty".
inline std::string test_name(std::string_view text) {
  std::string name;
  bool gap = false;
  auto word = [&](std::string_view w) {
    if (gap && !name.empty()) name += '_';
    gap = false;
    name += w;
  };
  for (std::size_t k = 0; k < text.size(); ++k) {
    const unsigned char c = static_cast<unsigned char>(text[k]);
    const bool digit_follows =
        k + 1 < text.size() && std::isdigit(static_cast<unsigned char>(text[k + 1])) != 0;
    if (std::isalnum(c) != 0) {
      word(std::string_view(&text[k], 1));
    } else if (c == '-' && digit_follows && (k == 0 || text[k - 1] == ' ')) {
      gap = true;
      word("minus");
    } else if (text.substr(k, 2) == "''") {
      gap = true;
      word("empty");
      ++k;
    } else {
      gap = true;
    }
  }
  return name;
}

// A parameter with its name: printed as the name and named by it (by_name).
template <class T>
struct Named {
  const char* name;
  T value;
};

template <class T>
void PrintTo(const Named<T>& named, std::ostream* out) {
  *out << named.name;
}

// The name generator of cases that carry a `name`.
inline constexpr auto by_name = [](const auto& info) { return std::string(info.param.name); };

}  // namespace spinshear::test_support
