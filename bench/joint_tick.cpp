// Control-tick cost of the joint core (bench/bench_joint.py runs this under callgrind).
// One joint on the hil_mocks plant, closed loop, moving back and forth, with the bus slave
// polled every tick: N ticks of JointController::tick() and JointSlave::poll().
#include <stdio.h>
#include <stdlib.h>

#include "as5047_model.h"
#include "joint_controller.h"
#include "joint_slave.h"
#include "motor_plant.h"
#include "ram_storage.h"
#include "sim_clock.h"

using namespace milabot;

int main(int argc, char** argv) {
  const int ticks = argc > 1 ? atoi(argv[1]) : 5000;
  hil::SimClock clock(1000);
  hil::RamStorage flash;
  hil::MotorPlant plant(hil::gm3506_joint_plant());
  hil::As5047Model out_enc(11), mot_enc(12);
  out_enc.attach(plant.output_angle_ptr());
  mot_enc.attach(plant.rotor_angle_ptr());
  joint::JointParams params = joint::default_joint_params();
  joint::JointController core(params, out_enc, mot_enc, plant, clock, flash);
  joint::JointSlave slave(bus::kJointAddressBase, core);
  core.boot();
  if (core.command(joint::Command::kCalibrate) != joint::Result::kOk) return 1;
  slave.begin(1, 0x0100, clock.millis());
  slave.registers().set_u16(bus::reg::kWatchdogTimeoutMs, 0);
  if (core.command(joint::Command::kClosedLoop) != joint::Result::kOk) return 1;
  float target = 0.8f;
  for (int i = 0; i < ticks; ++i) {
    if (i % 2000 == 0) {
      core.move_to(target, 0.0f);
      target = -target;
    }
    plant.advance(1e-3);
    clock.advance_us(1000);
    core.tick();
    slave.poll(clock.millis());
  }
  printf("ticks %d state %s faults %u position %.4f\n", ticks, joint::state_name(core.state()),
         core.faults(), static_cast<double>(core.position()));
  return core.faults() == 0 ? 0 : 2;
}
