#include "dst/engine/contact_law.hpp"

namespace dst::contact {

std::optional<FrictionModel> FrictionModelFromKeyword(std::string_view keyword) {
  for (const auto& e : kFrictionRules)
    if (keyword == e.keyword) return e.model;
  return std::nullopt;
}

const char* FrictionKeyword(FrictionModel m) {
  for (const auto& e : kFrictionRules)
    if (e.model == m) return e.keyword;
  return "?";
}

}  // namespace dst::contact
