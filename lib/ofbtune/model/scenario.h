#pragma once
// A scenario: plant, trajectory, delays, observer, gains and integrator settings of one closed-
// loop run. Plain config structs with their defaults in place; SI units inside (the TOML file
// uses degrees and milliseconds where its key says so, see scenario_file.h).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ofbtune/model/delay_profile.h"
#include "ofbtune/model/gains.h"

namespace ofbtune {

constexpr double kDegreesPerRadian = 57.29577951308232;

struct PlantSpec {
  /// "two_link_arm" (paper Sec. VI) or "pendulum" (one link with gravity).
  std::string model = "two_link_arm";
  /// two_link_arm: inertia parameters p1, p2, p3 of M(q), kg m^2 (paper Sec. VI).
  std::vector<double> p{3.473, 0.196, 0.242};
  /// Viscous friction per joint, N m s (paper: fd1 = 5.3, fd2 = 1.1).
  std::vector<double> friction{5.3, 1.1};
  /// tau_d(t) = amplitude * sin(frequency * t), N m and rad/s (paper: [0.2, 0.1], 1/4).
  std::vector<double> disturbance_amplitude{0.2, 0.1};
  double disturbance_frequency = 0.25;
  /// pendulum: mass (kg), length (m), gravity (m/s^2).
  double mass = 1.0;
  double length = 1.0;
  double gravity = 9.81;
  std::vector<double> initial_position{0.0, 0.0};  ///< q(0), rad (keys without a unit suffix are SI)
  std::vector<double> initial_velocity{0.0, 0.0};  ///< rad/s
  /// Torque saturation per joint, N m; empty = off (the paper has none).
  std::vector<double> torque_limit;
};

struct TrajectorySpec {
  /// "paper": x_d = amplitude sin(frequency t)(1 - exp(-ramp t^3)) (paper Sec. VI).
  std::string kind = "paper";
  std::vector<double> amplitude_rad{40.0 / kDegreesPerRadian, 20.0 / kDegreesPerRadian};
  double frequency = 1.5;  ///< rad/s
  double ramp = 0.01;      ///< 1/s^3
};

struct ObserverSpec {
  int hidden_neurons = 5;        ///< N of (2), (7)
  std::string activation = "tanh";
  std::uint64_t seed = 1;        ///< draws V1(0), V2(0) uniform in [-1, 1] (design.md §1)
  std::optional<Eigen::MatrixXd> initial_V1;  ///< n x N; drawn from seed if absent
  std::optional<Eigen::MatrixXd> initial_V2;  ///< n x N
  /// Projection bounds Wbar, V1bar, V2bar on the Frobenius norms (Assumption 4, eq. (8)).
  std::vector<double> weight_bound{100.0, 100.0, 100.0};
  std::optional<std::vector<double>> initial_position;  ///< xhat(0), rad; default q(0)
  std::optional<std::vector<double>> initial_velocity;  ///< xhatdot(0), rad/s; default 0
};

struct SensorSpec {
  /// Gaussian noise on measured q, standard deviation per joint in rad; empty or 0 = off.
  std::vector<double> noise_std_rad;
  /// Quantization step of measured q in rad (encoder resolution); 0 = off.
  double quantization_rad = 0.0;
  /// Noise is drawn once per sensor sample (held in between), at this rate.
  double rate_hz = 1000.0;
  std::uint64_t seed = 1;
};

struct IntegratorSpec {
  std::string method = "rk4";  ///< "rk4" (fixed step, fast) or "cvode" (adaptive reference)
  /// rk4: the step; cvode: the max step. 0 = chosen from the scenario (see simulator.h).
  double step_s = 0.0;
  double rtol = 1.0e-6;  ///< cvode only
  double atol = 1.0e-9;  ///< cvode only
};

struct Scenario {
  std::string name = "unnamed";
  std::string source;          ///< the file it came from, for messages
  double duration_s = 20.0;
  double sample_rate_hz = 1000.0;  ///< RMS samples at t = 1/rate, 2/rate, ..., duration
  /// A run whose |q|, |qdot|, |xhat| or |xhatdot| exceeds this (rad, rad/s) is diverged.
  double divergence_bound = 1.0e3;
  PlantSpec plant;
  TrajectorySpec trajectory;
  DelayProfile delay_controller = DelayProfile::Sinusoid(2e-3, 0.1, 10e-3);  ///< tau_c(t)
  DelayProfile delay_plant = DelayProfile::Sinusoid(2e-3, 0.1, 10e-3);       ///< tau_p(t)
  bool has_delay_section = true;  ///< false when the file had no [delay.controller]
  ObserverSpec observer;
  Gains gains;
  SensorSpec sensor;
  IntegratorSpec integrator;

  int dof() const;  ///< n, from the plant model

  /// Checks every field (names it, its value and the rule it breaks); throws InputError.
  void Validate() const;
};

}  // namespace ofbtune
