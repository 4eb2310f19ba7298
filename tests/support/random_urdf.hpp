#pragma once
// Random URDF trees for tests: revolute, continuous, prismatic and fixed joints with random origins,
// axes and inertias (some links massless or without <inertial>), deterministic for a given seed.
#include <string>
#include <vector>

namespace telewalk::testing {

struct RandomUrdf {
  std::string xml;
  std::vector<std::string> movable_joints;  ///< names of the non-fixed joints
  std::vector<std::string> links;
};

RandomUrdf makeRandomUrdf(unsigned seed, int n_links);

}  // namespace telewalk::testing
