// The family protocols and their keywords: the one list behind a family file's
// `protocol:` (schemas/family.schema.json), a table's protocol column, which the
// sweep writes, and `dst predict --protocol`, which the fitter reads. Header
// only and dependency free, so the sweep and the fitter share it without either
// knowing the other (the fitter knows no engine).
#pragma once

#include <optional>
#include <string_view>

namespace dst {

// How a family places its runs in the control plane.
enum class Protocol {
  kConstPhi,    // phi x rate, volume control
  kBinary,      // frictional_fraction x J, binary friction
  kConstFclPd,  // fcl (= f_cl/(P d)) x J, CLM
  kConstFclGd,  // fcl_gd (= f_cl/(gammadot eta0 d)) x J, CLM; fcl = fcl_gd J
  kDFamily,     // D, alpha, J0 x J, CLM; fcl = D (J/J0)^-alpha
  kGrid,        // any run keys
};

struct ProtocolKeyword {
  Protocol protocol;
  const char* keyword;
};

// In enum order (a static_assert below); the family schema's enum is this list
// (FamilySchema.ProtocolEnumIsTheProtocolTable).
inline constexpr ProtocolKeyword kProtocolKeywords[] = {
    {Protocol::kConstPhi, "const_phi"},       {Protocol::kBinary, "binary"},
    {Protocol::kConstFclPd, "const_fcl_pd"}, {Protocol::kConstFclGd, "const_fcl_gd"},
    {Protocol::kDFamily, "d_family"},         {Protocol::kGrid, "grid"},
};

constexpr bool ProtocolTableIsInEnumOrder() {
  int k = 0;
  for (const auto& e : kProtocolKeywords)
    if (static_cast<int>(e.protocol) != k++) return false;
  return k == static_cast<int>(Protocol::kGrid) + 1;
}
static_assert(ProtocolTableIsInEnumOrder(), "kProtocolKeywords: one row per Protocol, in enum order");

constexpr const char* KeywordOf(Protocol p) { return kProtocolKeywords[static_cast<int>(p)].keyword; }

constexpr std::optional<Protocol> ProtocolFromKeyword(std::string_view keyword) {
  for (const auto& e : kProtocolKeywords)
    if (keyword == e.keyword) return e.protocol;
  return std::nullopt;
}

}  // namespace dst
