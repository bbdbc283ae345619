// Bus master figures: the real master core (BusManager, Interpreter, Session) on fake modules
// over the simulated I2C bus. Prints one "[figure] name value unit" line per figure.
//   - wire time of one full-robot cycle (5 joints WRITE_READ + 5 grippers READ) at 400 kHz, and
//     the refresh rate it allows;
//   - host CPU time per 10 ms cycle (poll + interpreter tick), while walking;
//   - time of one HMAC-SHA256 authentication (mbedTLS), host CPU.
#include <stdio.h>
#include <time.h>

#include "../tests/test_master/rig.h"

using namespace milabot;

static double now_s() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

int main() {
  test::Rig rig;
  const uint64_t wire0 = rig.bus_.stats().wire_time_us;
  const uint32_t bytes0 = rig.bus_.stats().bytes;
  const int cycles = 1000;
  for (int i = 0; i < cycles; ++i) rig.tick();
  const double wire_us = static_cast<double>(rig.bus_.stats().wire_time_us - wire0) / cycles;
  printf("[figure] bus_wire_time_per_cycle %.0f us\n", wire_us);
  printf("[figure] bus_bytes_per_cycle %.0f bytes\n",
         static_cast<double>(rig.bus_.stats().bytes - bytes0) / cycles);
  printf("[figure] full_state_refresh_max %.0f Hz (at 400 kHz, CRC included)\n", 1e6 / wire_us);

  // Walking: CPU per cycle of the master's own code plus the fakes and simulated bus.
  const milabot_v1_Pose start = test::standard_start();
  std::vector<milabot_v1_Step> steps;
  uint32_t id = 1;
  int x = 0;
  for (int s = 0; s < 5; ++s) {
    steps.push_back(test::release_step(id++, milabot_v1_Foot_FOOT_B));
    steps.push_back(test::move_step(id++, milabot_v1_MoveKind_MOVE_STEP_FULL, milabot_v1_Foot_FOOT_B,
                                    test::vec(x + 4, 0, 0), milabot_v1_Heading_HEADING_PLUS_X));
    steps.push_back(test::grip_step(id++, milabot_v1_Foot_FOOT_B));
    steps.push_back(test::release_step(id++, milabot_v1_Foot_FOOT_A));
    steps.push_back(test::move_step(id++, milabot_v1_MoveKind_MOVE_STEP_FULL, milabot_v1_Foot_FOOT_A,
                                    test::vec(x + 2, 0, 0), milabot_v1_Heading_HEADING_PLUS_X));
    steps.push_back(test::grip_step(id++, milabot_v1_Foot_FOOT_A));
    x += 2;
  }
  if (rig.submit(1, steps, true, &start) != milabot_v1_ErrorCode_ERROR_NONE) return 1;
  const double t0 = now_s();
  int n = 0;
  while (rig.interpreter_.state() != master::Interpreter::State::kIdle && n < 200000) {
    rig.tick();
    ++n;
  }
  const double cpu = now_s() - t0;
  printf("[figure] walk_5_strides_sim_time %.1f s (%zu steps)\n", n * 0.01, steps.size());
  printf("[figure] host_cpu_per_cycle %.1f us (poll + tick + fakes)\n", 1e6 * cpu / n);

  master::MbedTlsHmac hmac;
  uint8_t key[32] = {1}, nonce[16] = {2}, client[16] = {3}, out[32];
  const uint8_t label[] = "milabot-auth-v1";
  const master::ByteSpan parts[3] = {{label, 15}, {nonce, 16}, {client, 16}};
  const double h0 = now_s();
  for (int i = 0; i < 10000; ++i) hmac.sha256(key, 32, parts, 3, out);
  printf("[figure] hmac_sha256_auth %.2f us (host CPU)\n", (now_s() - h0) * 1e6 / 10000);
  printf("[figure] ram_interpreter %zu bytes (64-step window)\n", sizeof(master::Interpreter));
  printf("[figure] ram_session %zu bytes (per link; Wi-Fi + USB = 2)\n", sizeof(master::Session));
  printf("[figure] ram_bus_manager %zu bytes\n", sizeof(master::BusManager));
  return 0;
}
