// fires/geometry/iss/rejection.hpp — why an ISS operation was not applied.
//
// Every ISS tool is transactional: it returns a new network or throws IssRejection, leaving the
// input untouched. `rule` is a short stable code (the `rule` field of fires-iss's JSON), `what()`
// one sentence a person drawing can act on, naming the rule, the curves and the distance.
#pragma once

#include <stdexcept>
#include <string>

namespace fires::geometry::iss {

/// Rule codes (see docs/iss.md "Diagnostics" for what triggers each).
namespace rules {
inline constexpr const char* kRule1 = "rule1";                      ///< ends on the same polyline (Fig. 5.1 a)
inline constexpr const char* kRule2 = "rule2";                      ///< crosses without meeting (Fig. 5.1 b)
inline constexpr const char* kOffNetwork = "off_network";           ///< an end farther than ε_int from the network
inline constexpr const char* kFirstCurveOpen = "first_curve_open";  ///< the first curve must be closed
inline constexpr const char* kClosedNoCrossing = "closed_without_crossing";
inline constexpr const char* kNoCommonFace = "no_common_face";  ///< consecutive crossings share no face
inline constexpr const char* kOutsideFaces = "outside_faces";   ///< runs outside every face, not a closure
inline constexpr const char* kTwoBorders = "two_borders";       ///< a closure between two borders (use glue)
inline constexpr const char* kAmbiguousCrossing = "ambiguous_crossing";
inline constexpr const char* kRunsAlong = "runs_along";  ///< drawn along a curve instead of across
inline constexpr const char* kTooShort = "too_short";
inline constexpr const char* kBadCurve = "bad_curve";  ///< too few points, non-finite coordinates
inline constexpr const char* kNothingSelected = "nothing_selected";
inline constexpr const char* kDelete = "delete";  ///< the delete would break the surface
inline constexpr const char* kHole = "hole";
inline constexpr const char* kGlue = "glue";
inline constexpr const char* kSkin = "skin";
inline constexpr const char* kMirror = "mirror";
inline constexpr const char* kAlign = "align";
inline constexpr const char* kUndo = "undo";
inline constexpr const char* kRedo = "redo";
inline constexpr const char* kInternal = "internal";  ///< a bug: the result failed validate()
}  // namespace rules

class IssRejection : public std::runtime_error {
 public:
  IssRejection(std::string rule, const std::string& text) : std::runtime_error(text), rule_(std::move(rule)) {}
  const std::string& rule() const { return rule_; }

 private:
  std::string rule_;
};

}  // namespace fires::geometry::iss
