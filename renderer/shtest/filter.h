// --filter: GoogleTest's syntax. "POS[:POS...][-NEG[:NEG...]]", each pattern a glob over
// "suite.name" where * matches any run of characters and ? one character.
#pragma once

#include <string_view>

namespace shadelab::shtest {

bool globMatch(std::string_view pattern, std::string_view text);

// Whether `fullName` passes `filter`; an empty filter (or empty positive part) means "*".
bool filterMatches(std::string_view filter, std::string_view fullName);

}  // namespace shadelab::shtest
