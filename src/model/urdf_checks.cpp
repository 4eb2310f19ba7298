#include "model/urdf_checks.hpp"

#include <fmt/format.h>
#include <tinyxml.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "model/robot_model.hpp"

namespace telewalk::model {

namespace {

// "file:line:column" of an offset into the text.
std::string textPosition(const std::string& xml, std::size_t offset, const std::string& source) {
  int line = 1, column = 1;
  for (std::size_t i = 0; i < offset && i < xml.size(); ++i) {
    if (xml[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return fmt::format("{}:{}:{}", source, line, column);
}

class ElementChecker {
 public:
  explicit ElementChecker(std::string source) : source_(std::move(source)) {}

  const std::string& source() const { return source_; }

  [[noreturn]] void fail(const TiXmlElement& e, const std::string& what) const {
    throw ModelError(fmt::format("{}:{}: {}", source_, e.Row(), what));
  }

  // Whitespace-separated numbers of an attribute; each must parse completely and be finite.
  std::vector<double> numbers(const TiXmlElement& e, const char* attr, std::size_t count, const std::string& owner,
                              bool required) const {
    const char* text = e.Attribute(attr);
    if (text == nullptr) {
      if (required) fail(e, fmt::format("{}: <{}> needs the attribute {}", owner, e.Value(), attr));
      return {};
    }
    std::vector<double> out;
    const char* p = text;
    while (true) {
      while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
      if (*p == '\0') break;
      const char* end = p;
      while (*end != '\0' && *end != ' ' && *end != '\t' && *end != '\n' && *end != '\r') ++end;
      const std::string token(p, end);
      char* stop = nullptr;
      const double v = std::strtod(token.c_str(), &stop);
      if (stop == token.c_str() || *stop != '\0')
        fail(e, fmt::format("{}: <{} {}=\"{}\">: '{}' is not a number", owner, e.Value(), attr, text, token));
      if (!std::isfinite(v))
        fail(e, fmt::format("{}: <{} {}=\"{}\">: '{}' is not a finite number", owner, e.Value(), attr, text, token));
      out.push_back(v);
      p = end;
    }
    if (out.size() != count)
      fail(e, fmt::format("{}: <{} {}=\"{}\">: expected {} number{}, got {}", owner, e.Value(), attr, text, count,
                          count == 1 ? "" : "s", out.size()));
    return out;
  }

  double number(const TiXmlElement& e, const char* attr, const std::string& owner, bool required,
                double fallback = 0) const {
    const auto v = numbers(e, attr, 1, owner, required);
    return v.empty() ? fallback : v[0];
  }

  void origin(const TiXmlElement& parent, const std::string& owner) const {
    const TiXmlElement* o = parent.FirstChildElement("origin");
    if (o == nullptr) return;
    for (double v : numbers(*o, "xyz", 3, owner, false))
      if (std::abs(v) > UrdfLimits::kMaxOffset)
        fail(*o, fmt::format("{}: <origin xyz>: {} m is outside [-{}, {}] m", owner, v, UrdfLimits::kMaxOffset,
                             UrdfLimits::kMaxOffset));
    for (double v : numbers(*o, "rpy", 3, owner, false))
      if (std::abs(v) > UrdfLimits::kMaxAngle)
        fail(*o, fmt::format("{}: <origin rpy>: {} rad is outside [-2 pi, 2 pi]", owner, v));
  }

  void inertial(const TiXmlElement& link, const std::string& owner) const {
    const TiXmlElement* in = link.FirstChildElement("inertial");
    if (in == nullptr) return;
    origin(*in, owner);
    const TiXmlElement* mass = in->FirstChildElement("mass");
    if (mass == nullptr) fail(*in, fmt::format("{}: <inertial> without <mass>", owner));
    const double m = number(*mass, "value", owner, true);
    if (!(m > 0 && m <= UrdfLimits::kMaxLinkMass))
      fail(*mass, fmt::format("{}: mass {} kg is outside (0, {:g}] kg (a link without mass has no <inertial>)", owner, m,
                              UrdfLimits::kMaxLinkMass));
    const TiXmlElement* inertia = in->FirstChildElement("inertia");
    if (inertia == nullptr) fail(*in, fmt::format("{}: <inertial> without <inertia>", owner));
    const char* names[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
    double v[6];
    for (int k = 0; k < 6; ++k) v[k] = number(*inertia, names[k], owner, true);
    Eigen::Matrix3d I;
    I << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
    const Eigen::Vector3d d = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I, Eigen::EigenvaluesOnly).eigenvalues();
    if (!(d.minCoeff() > 0))
      fail(*inertia, fmt::format("{}: inertia is not positive definite (principal moments {:.6g}, {:.6g}, {:.6g} kg m^2; "
                                 "each must be > 0)",
                                 owner, d[0], d[1], d[2]));
    // Principal moments of a real body: each at most the sum of the other two (Simbody's own slop).
    const double slop = std::max(d.sum(), 1.0) * 1e-12;
    if (d[0] + d[1] + slop < d[2])
      fail(*inertia, fmt::format("{}: inertia breaks the triangle inequality: principal moments {:.6g} + {:.6g} < {:.6g} "
                                 "kg m^2 (no rigid body has them)",
                                 owner, d[0], d[1], d[2]));
  }

  void geometry(const TiXmlElement& link, const char* kind, const std::string& owner) const {
    for (const TiXmlElement* g = link.FirstChildElement(kind); g != nullptr; g = g->NextSiblingElement(kind)) {
      origin(*g, owner);
      const TiXmlElement* geo = g->FirstChildElement("geometry");
      if (geo == nullptr) continue;
      auto positive = [&](const TiXmlElement& e, const char* attr, std::size_t count) {
        for (double x : numbers(e, attr, count, owner, true))
          if (!(x > 0 && x <= UrdfLimits::kMaxOffset))
            fail(e, fmt::format("{}: <{}> <{} {}>: {} m is outside (0, {:g}] m", owner, kind, e.Value(), attr, x,
                                UrdfLimits::kMaxOffset));
      };
      if (const TiXmlElement* b = geo->FirstChildElement("box")) positive(*b, "size", 3);
      if (const TiXmlElement* s = geo->FirstChildElement("sphere")) positive(*s, "radius", 1);
      if (const TiXmlElement* c = geo->FirstChildElement("cylinder")) {
        positive(*c, "radius", 1);
        positive(*c, "length", 1);
      }
    }
  }

  void joint(const TiXmlElement& j, const std::string& owner) const {
    origin(j, owner);
    const char* type_attr = j.Attribute("type");
    const std::string type = type_attr ? type_attr : "";
    if (const TiXmlElement* axis = j.FirstChildElement("axis")) numbers(*axis, "xyz", 3, owner, false);
    const TiXmlElement* limit = j.FirstChildElement("limit");
    if (limit == nullptr) return;
    const double velocity = number(*limit, "velocity", owner, false);
    const double effort = number(*limit, "effort", owner, false);
    if (velocity < 0)
      fail(*limit, fmt::format("{}: velocity limit {} is negative: expected >= 0 (0: none)", owner, velocity));
    if (effort < 0) fail(*limit, fmt::format("{}: effort limit {} is negative: expected >= 0 (0: none)", owner, effort));
    if (type == "continuous") return;  // position limits do not apply
    const double lower = number(*limit, "lower", owner, false);
    const double upper = number(*limit, "upper", owner, false);
    if (!(lower <= upper))
      fail(*limit, fmt::format("{}: lower limit {} > upper limit {}: expected lower <= upper", owner, lower, upper));
  }

 private:
  std::string source_;
};

// The joints must form a tree over the links: each names an existing parent and child link, a link is
// the child of one joint at most, and following parents from any link ends at a root (no cycle).
// urdfdom leaks the links of a cycle (shared pointers both ways), so this is checked before it runs.
void checkTree(const TiXmlElement& robot, const UrdfLines& lines, const ElementChecker& check) {
  std::map<std::string, std::string> parent_of;  // child link -> parent link
  for (const TiXmlElement* j = robot.FirstChildElement("joint"); j != nullptr; j = j->NextSiblingElement("joint")) {
    const std::string owner = fmt::format("joint '{}'", j->Attribute("name"));
    auto linkOf = [&](const char* role) {
      const TiXmlElement* e = j->FirstChildElement(role);
      const char* link = e ? e->Attribute("link") : nullptr;
      if (link == nullptr) check.fail(*j, fmt::format("{}: needs <{} link=\"...\"/>", owner, role));
      if (!lines.links.count(link)) check.fail(*e, fmt::format("{}: <{}> names no link: '{}'", owner, role, link));
      return std::string(link);
    };
    const std::string parent = linkOf("parent"), child = linkOf("child");
    if (parent == child) check.fail(*j, fmt::format("{}: link '{}' is its own parent", owner, child));
    if (!parent_of.emplace(child, parent).second)
      check.fail(*j, fmt::format("{}: link '{}' is already the child of another joint", owner, child));
  }
  std::map<std::string, int> state;  // 1: on the current path, 2: leads to a root
  for (const auto& [start, line] : lines.links) {
    std::vector<std::string> path;
    std::string link = start;
    bool cycle = false;
    while (true) {
      if (auto st = state.find(link); st != state.end()) {
        cycle = st->second == 1;  // back on the current path
        break;
      }
      state[link] = 1;
      path.push_back(link);
      auto up = parent_of.find(link);
      if (up == parent_of.end()) break;  // a root
      link = up->second;
    }
    if (cycle)
      throw ModelError(fmt::format("{}:{}: link '{}' is part of a cycle of joints", check.source(), lines.links.at(link), link));
    for (const auto& l : path) state[l] = 2;
  }
}

}  // namespace

std::string UrdfLines::link(const std::string& source, const std::string& name) const {
  auto it = links.find(name);
  return it == links.end() ? source + ": " : fmt::format("{}:{}: ", source, it->second);
}

std::string UrdfLines::joint(const std::string& source, const std::string& name) const {
  auto it = joints.find(name);
  return it == joints.end() ? source + ": " : fmt::format("{}:{}: ", source, it->second);
}

void checkUrdfText(const std::string& xml, const std::string& source) {
  if (xml.size() > UrdfLimits::kMaxFileBytes)
    throw ModelError(fmt::format("{}: {} bytes is larger than the {} MiB accepted for a URDF", source, xml.size(),
                                 UrdfLimits::kMaxFileBytes >> 20));
  if (xml.find_first_not_of(" \t\r\n") == std::string::npos)
    throw ModelError(fmt::format("{}: the URDF is empty", source));
  if (const auto nul = xml.find('\0'); nul != std::string::npos)
    throw ModelError(fmt::format("{}: a NUL byte: a URDF is text (binary file?)", textPosition(xml, nul, source)));
  // Element depth without recursion: '<name' opens, '</' and '/>' close; comments, CDATA, processing
  // instructions and declarations are skipped; quoted attribute values may hold '>'.
  int depth = 0;
  const std::size_t n = xml.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (xml[i] != '<') continue;
    auto skipTo = [&](const char* end) {
      const auto k = xml.find(end, i + 1);
      i = k == std::string::npos ? n : k + std::strlen(end) - 1;
    };
    if (xml.compare(i, 4, "<!--") == 0) {
      skipTo("-->");
    } else if (xml.compare(i, 9, "<![CDATA[") == 0) {
      skipTo("]]>");
    } else if (xml.compare(i, 2, "<?") == 0) {
      skipTo("?>");
    } else if (xml.compare(i, 2, "<!") == 0) {
      skipTo(">");
    } else if (xml.compare(i, 2, "</") == 0) {
      --depth;
      skipTo(">");
    } else {
      const std::size_t start = i;
      char quote = 0;
      std::size_t k = i + 1;
      for (; k < n; ++k) {
        if (quote != 0) {
          if (xml[k] == quote) quote = 0;
        } else if (xml[k] == '"' || xml[k] == '\'') {
          quote = xml[k];
        } else if (xml[k] == '>') {
          break;
        }
      }
      const bool self_closing = k < n && xml[k - 1] == '/';
      i = k;
      if (!self_closing && ++depth > UrdfLimits::kMaxDepth)
        throw ModelError(fmt::format("{}: elements nested more than {} deep (a URDF needs about 5)",
                                     textPosition(xml, start, source), UrdfLimits::kMaxDepth));
    }
  }
}

UrdfLines checkUrdfElements(const TiXmlDocument& doc, const std::string& source) {
  UrdfLines lines;
  const TiXmlElement* robot = doc.RootElement();
  if (robot == nullptr || std::strcmp(robot->Value(), "robot") != 0)
    throw ModelError(fmt::format("{}:{}: expected a <robot> root element", source, robot ? robot->Row() : 1));
  const ElementChecker check(source);
  // "link 'name'" of a named, not yet seen <link> or <joint>, whose line is recorded in `seen`.
  auto owner = [&](const TiXmlElement& e, std::map<std::string, int>& seen) {
    const char* name = e.Attribute("name");
    if (name == nullptr) check.fail(e, fmt::format("<{}> without a name", e.Value()));
    const std::string who = fmt::format("{} '{}'", e.Value(), name);
    if (!seen.emplace(name, e.Row()).second)
      check.fail(e, fmt::format("{} is defined twice (first at line {})", who, seen[name]));
    return who;
  };
  for (const TiXmlElement* l = robot->FirstChildElement("link"); l != nullptr; l = l->NextSiblingElement("link")) {
    const std::string who = owner(*l, lines.links);
    check.inertial(*l, who);
    check.geometry(*l, "collision", who);
    check.geometry(*l, "visual", who);
  }
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j != nullptr; j = j->NextSiblingElement("joint"))
    check.joint(*j, owner(*j, lines.joints));
  checkTree(*robot, lines, check);
  return lines;
}

}  // namespace telewalk::model
