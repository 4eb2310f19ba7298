#pragma once
// Checks of a URDF's text and elements before urdfdom sees it. urdfdom drops an element whose numbers
// do not parse (an <inertial> with mass "nan" vanishes, the link becomes massless) and reports no
// line for content errors, and TinyXML parses recursively. So, with a ModelError naming
// "file:line: element 'name': what, accepted range" on the first problem:
//  - the text: size cap, no NUL byte, element nesting depth capped (checked on the raw text, so the
//    recursive parser never sees a deep document);
//  - every <link>: <inertial> with a mass in (0, kMaxLinkMass] kg, a positive-definite inertia
//    that satisfies the triangle inequality; <collision>/<visual> primitives of positive size;
//  - every <joint>: ordered limits, non-negative velocity and effort limits, a finite axis;
//  - every <origin>: xyz finite with |v| <= kMaxOffset m, rpy finite with |angle| <= 2 pi.
// The line of every link and joint is kept, so that later errors can name it too.
#include <cstddef>
#include <map>
#include <string>

class TiXmlDocument;

namespace telewalk::model {

struct UrdfLimits {
  static constexpr std::size_t kMaxFileBytes = 16u << 20;  ///< real robots' URDFs are < 1 MiB; parsing 16 MiB takes ~4 s
  static constexpr int kMaxDepth = 1000;                    ///< URDF nests 4-5 deep
  static constexpr double kMaxLinkMass = 1e4;               ///< kg, ten tonnes per link
  static constexpr double kMaxOffset = 1e3;                 ///< m, any origin translation
  static constexpr double kMaxAngle = 6.283185307179586;    ///< rad, |rpy| components
};

/// Lines (1-based) of the <link> and <joint> elements by name.
struct UrdfLines {
  std::map<std::string, int> links, joints;
  /// "file:line: " for a link or joint ("file: " when unknown).
  std::string link(const std::string& source, const std::string& name) const;
  std::string joint(const std::string& source, const std::string& name) const;
};

/// Size, NUL bytes and nesting depth of the raw text. Throws ModelError.
void checkUrdfText(const std::string& xml, const std::string& source);

/// Element checks on a parsed document (see the file comment). Throws ModelError.
UrdfLines checkUrdfElements(const TiXmlDocument& doc, const std::string& source);

}  // namespace telewalk::model
