// SPDX-License-Identifier: Apache-2.0
// The Pelco-D device against the Pelco-D camera simulator over a pseudo-terminal: positions in
// and out through the extended commands, with garbage bytes and split reads on the line, lost
// replies (retries), and a hang-up.
#include <catch2/catch.hpp>
#include <thread>

#include "reach/core/error.h"
#include "reach/surveillance/devices/device_error.h"
#include "reach/surveillance/devices/pelco_d_device.h"

using namespace reach::surveillance;
using namespace std::chrono_literals;

namespace {
struct Rig {
  std::unique_ptr<PelcoDSimulator> sim;
  std::unique_ptr<PelcoDDevice> device;
};
Rig rig(PelcoDSimulatorOptions so, PelcoDOptions o = {}) {
  Pty pty = open_pty();
  so.max_pan_speed = so.max_tilt_speed = 200;  // degrees/s: fast moves for tests
  Rig r;
  auto client = open_serial(pty.slave_path, 9600);
  r.sim = std::make_unique<PelcoDSimulator>(std::move(pty.master), so);
  o.capabilities.min = {-M_PI, -0.2, 1};
  o.capabilities.max = {M_PI, M_PI / 2, 1};
  r.device = std::make_unique<PelcoDDevice>(std::move(client), o, "pelco-d:" + pty.slave_path);
  r.device->open();
  return r;
}
}  // namespace

TEST_CASE("Pelco-D device: positions round trip through the simulator", "[devices][pelco]") {
  auto r = rig({});
  // The head starts at pan 300 degrees (= -60) and tilt 46 degrees down.
  auto s = r.device->read_state();
  CHECK(s.pan == Approx(-M_PI / 3));
  CHECK(s.tilt == Approx(46 * M_PI / 180));
  r.device->move_to(-0.9, 0.7, 1);
  std::this_thread::sleep_for(300ms);
  s = r.device->read_state();
  // Hundredths of a degree on the wire: 0.01 degrees = 1.7e-4 rad of quantisation.
  CHECK(s.pan == Approx(-0.9).margin(1e-4));
  CHECK(s.tilt == Approx(0.7).margin(1e-4));
  // Across pan 0: from -0.9 rad to +0.3 rad the head turns the short way.
  r.device->move_to(0.3, 0.7, 1);
  std::this_thread::sleep_for(500ms);
  CHECK(r.device->read_state().pan == Approx(0.3).margin(1e-4));
  // Continuous motion, then stop: the head stays where the stop found it.
  r.device->set_velocity(0.5, 0, 0);
  std::this_thread::sleep_for(100ms);
  r.device->stop();
  const double a = r.device->read_state().pan;
  std::this_thread::sleep_for(100ms);
  CHECK(r.device->read_state().pan == a);
  CHECK(a > 0.3);
  CHECK(r.sim->bad_bytes() == 0);
}

TEST_CASE("Pelco-D device: garbage bytes and split writes on the line", "[devices][pelco]") {
  PelcoDSimulatorOptions so;
  so.garbage = true;
  so.split_writes = true;
  auto r = rig(so);
  for (int i = 0; i < 3; ++i)
    CHECK(r.device->read_state().pan == Approx(-M_PI / 3));
  CHECK(r.device->retries_used() == 0);
}

TEST_CASE("Pelco-D device: lost replies are retried, a dead line is an error", "[devices][pelco]") {
  PelcoDSimulatorOptions so;
  so.drop_every_nth_query = 3;  // every third query goes unanswered
  PelcoDOptions o;
  o.timeout = 100ms;
  auto r = rig(so, o);
  for (int i = 0; i < 4; ++i)
    CHECK(r.device->read_state().tilt == Approx(46 * M_PI / 180));
  CHECK(r.device->retries_used() >= 2);

  PelcoDSimulatorOptions hang;
  hang.hang_up_after_frames = 3;
  auto h = rig(hang, o);
  CHECK_THROWS_AS(
      [&] {
        for (int i = 0; i < 10; ++i)
          h.device->read_state();
      }(),
      reach::surveillance::DeviceError);
}
