#pragma once
// "Did you mean": the one typo-matcher of the campaign reader and the option parsers.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace spinshear::schema {

/// Edit distance (insertions, deletions, substitutions), used for "did you mean" suggestions.
std::size_t levenshtein(std::string_view a, std::string_view b);
/// The candidate nearest to `name` when it is plausibly a typo of it, else "".
std::string nearest_name(std::string_view name, const std::vector<std::string>& candidates);

}  // namespace spinshear::schema
