// Fuzzes the URDF reader (lib/ofbtune/model/detail/urdf_robot.cc): urdfdom's parse and the
// chain checks. Input: a first line "ROOT_LINK TIP_LINK", then the URDF text. An accepted chain
// has 1..8 moving joints, massive links and finite, symmetric M(0) from KDL.
#include <cmath>
#include <kdl/chaindynparam.hpp>
#include <sstream>

#include "fuzz_util.h"
#include "ofbtune/model/detail/urdf_robot.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ofbtune_fuzz::AcceptInputError([&] {
    const std::string text = ofbtune_fuzz::Text(data, size);
    const size_t newline = text.find('\n');
    if (newline == std::string::npos) return;
    std::istringstream header(text.substr(0, newline));
    std::string root, tip;
    header >> root >> tip;
    const ofbtune::UrdfRobot robot = ofbtune::ReadUrdfRobot(text.substr(newline + 1), "fuzz.urdf", root, tip, 8);
    const size_t n = robot.links.size();
    if (n < 1 || n > 8) ofbtune_fuzz::Fail("a chain of " + std::to_string(n) + " joints was accepted");
    for (const auto& link : robot.links)
      if (!(link.mass_kg > 0.0)) ofbtune_fuzz::Fail("a massless moving link was accepted");
    const KDL::Chain chain = ofbtune::MakeKdlChain(robot, std::vector<double>(n, 1.0), std::vector<double>(n, 1.0), 0.0,
                                                   {0.0, 0.0, 0.0});
    if (chain.getNrOfJoints() != n) ofbtune_fuzz::Fail("the KDL chain has another joint count");
    KDL::ChainDynParam dynamics(chain, KDL::Vector(0, 0, -9.81));
    KDL::JntArray q(n);
    KDL::JntSpaceInertiaMatrix M(n);
    dynamics.JntToMass(q, M);
    for (size_t i = 0; i < n; ++i)
      for (size_t j = 0; j < n; ++j)
        if (!std::isfinite(M(i, j)) || std::abs(M(i, j) - M(j, i)) > 1e-9 * (1.0 + std::abs(M(i, j))))
          ofbtune_fuzz::Fail("M(0) is not finite and symmetric");
  });
  return 0;
}
