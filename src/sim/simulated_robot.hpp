#pragma once
// What a simulated robot offers beyond io::RobotInterface: integration of part of a control period
// with the references in force. The time-true robot (sim/cycle_timing.hpp) needs it to apply each
// cycle's references when the controller's computation really ended, not at the period boundary.
// An engine (the Simbody plant, a second engine) implements it once; the time-true robot then works
// over it unchanged.
#include "io/robot_interface.hpp"

namespace telewalk::sim {

class SimulatedRobot : public io::RobotInterface {
 public:
  /// Integrates the dynamics up to simulated time `t_s` [s] with the references in force, without
  /// taking a sensor sample. `t_s` lies within the current period (between the last boundary and the
  /// next one); waitForNextCycle() then integrates the rest of the period and samples the sensors.
  virtual void integrateWithinPeriod(double t_s) = 0;
  /// Simulated time [s] of the last period boundary (the start of the current cycle).
  virtual double cycleStartTime() const = 0;
  virtual bool hasFallen() const = 0;
};

}  // namespace telewalk::sim
