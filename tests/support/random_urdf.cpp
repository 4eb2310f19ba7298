#include "support/random_urdf.hpp"

#include <cmath>
#include <random>
#include <sstream>

namespace telewalk::testing {

RandomUrdf makeRandomUrdf(unsigned seed, int n_links) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> pos(0.05, 1.0);
  RandomUrdf out;
  std::ostringstream x;
  x.precision(17);
  x << "<?xml version=\"1.0\"?>\n<robot name=\"random_" << seed << "\">\n";
  auto inertial = [&](bool massless) {
    if (massless) return std::string();
    std::ostringstream s;
    s.precision(17);
    const double m = pos(rng) * 3.0;
    // A box inertia, rotated by the inertial origin's rpy.
    const double a = pos(rng) * 0.3, b = pos(rng) * 0.3, c = pos(rng) * 0.3;
    s << "  <inertial><origin xyz=\"" << 0.1 * u(rng) << " " << 0.1 * u(rng) << " " << 0.1 * u(rng)
      << "\" rpy=\"" << u(rng) << " " << u(rng) << " " << u(rng) << "\"/><mass value=\"" << m
      << "\"/><inertia ixx=\"" << m * (b * b + c * c) / 12 << "\" ixy=\"0\" ixz=\"0\" iyy=\""
      << m * (a * a + c * c) / 12 << "\" iyz=\"0\" izz=\"" << m * (a * a + b * b) / 12 << "\"/></inertial>\n";
    return s.str();
  };
  for (int i = 0; i < n_links; ++i) {
    const std::string name = "link_" + std::to_string(i);
    out.links.push_back(name);
    const bool massless = i > 0 && (rng() % 5 == 0);
    x << " <link name=\"" << name << "\">\n" << inertial(massless) << " </link>\n";
  }
  for (int i = 1; i < n_links; ++i) {
    const int parent = static_cast<int>(rng() % static_cast<unsigned>(i));
    const unsigned kind = rng() % 8;
    const char* type = kind < 4 ? "revolute" : kind < 5 ? "continuous" : kind < 6 ? "prismatic" : "fixed";
    const std::string jname = "joint_" + std::to_string(i);
    if (std::string(type) != "fixed") out.movable_joints.push_back(jname);
    x << " <joint name=\"" << jname << "\" type=\"" << type << "\">\n"
      << "  <parent link=\"link_" << parent << "\"/><child link=\"link_" << i << "\"/>\n"
      << "  <origin xyz=\"" << 0.3 * u(rng) << " " << 0.3 * u(rng) << " " << 0.3 * u(rng) << "\" rpy=\""
      << 3 * u(rng) << " " << 1.5 * u(rng) << " " << 3 * u(rng) << "\"/>\n"
      << "  <axis xyz=\"" << u(rng) << " " << u(rng) << " " << u(rng) << "\"/>\n";
    if (std::string(type) == "revolute" || std::string(type) == "prismatic")
      x << "  <limit lower=\"-2\" upper=\"2\" effort=\"10\" velocity=\"3\"/>\n";
    x << " </joint>\n";
  }
  x << "</robot>\n";
  out.xml = x.str();
  return out;
}

}  // namespace telewalk::testing
