#include "dst/engine/contact_law.hpp"

namespace dst::contact {

std::optional<FrictionModel> FrictionModelFromKeyword(std::string_view keyword) {
  for (const auto& e : kFrictionRules)
    if (keyword == e.keyword) return e.model;
  return std::nullopt;
}

}  // namespace dst::contact
