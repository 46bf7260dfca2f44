# SPDX-License-Identifier: MIT
"""The real attituded on its simulator sending MAVLink 2 over UDP, received and decoded
by an independent implementation (node-mavlink, tests/mavlink/listen.js).

Expectations come from the scenario's physics and the MAVLink definitions, never from
our encoder. Environment: ATTITUDED, NODE_PATH (the pinned decoder), LISTEN_JS.
"""
import json
import math
import os
import socket
import subprocess
import time
import unittest

from attituded_harness import Daemon, StopsDaemon

LISTEN_JS = os.environ["LISTEN_JS"]
G0 = 9.80665
ROLL, PITCH = 20.0, -10.0

# Filter output at rest: the accel tilt through the tau_s = 1.75 s low-pass. The sim's
# accel noise (0.0004 g/sqrt(Hz)) leaves a tilt error of about 0.0004 * sqrt(1 / (4 tau))
# rad = 0.009 deg (1 sigma); the start transient (first sample's noise, up to ~0.5 deg)
# has decayed by exp(-3 s / 1.75 s) to < 0.1 deg when the window opens at 3 s. A mean
# over the window, float32 on the wire (1e-7 relative): 0.1 deg holds it with margin;
# a sign or an axis swap is off by 20 deg or more.
ANGLE_TOL_DEG = 0.1
# HIGHRES_IMU: one sample's accel noise is at most 0.0004 g * sqrt(500 Hz) = 0.0089 g
# = 0.088 m/s^2 (1 sigma, a 1 kHz chip rate); over >= 25 messages the mean's 5 sigma is
# 0.088 m/s^2. The accel quantum (8 g range) is 0.0024 m/s^2.
ACCEL_TOL = 0.09


def free_udp_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


class Listener:
    """node listen.js PORT SECONDS; result() is its JSON summary."""

    def __init__(self, port, seconds, skip_s=0.0):
        self.proc = subprocess.Popen(["node", LISTEN_JS, str(port), str(seconds), str(skip_s)],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline().strip()
        if line != "listening":
            self.proc.kill()
            raise RuntimeError("listener did not start: " + line + self.proc.stderr.read())

    def result(self, timeout=30):
        out, err = self.proc.communicate(timeout=timeout)
        if self.proc.returncode != 0:
            raise RuntimeError("listener failed: " + err)
        return json.loads(out.strip().splitlines()[-1])


def mavlink_section(port, **rates):
    keys = "\n".join(f"{k} = {v}" for k, v in rates.items())
    return f'\n[mavlink]\nenabled = true\ntarget = "127.0.0.1:{port}"\nsystem_id = 42\n{keys}\n'


def quat_from_euler_deg(roll, pitch, yaw):
    """ZYX (yaw, pitch, roll) body -> NED, w x y z (the aerospace convention)."""
    cr, sr = math.cos(math.radians(roll) / 2), math.sin(math.radians(roll) / 2)
    cp, sp = math.cos(math.radians(pitch) / 2), math.sin(math.radians(pitch) / 2)
    cy, sy = math.cos(math.radians(yaw) / 2), math.sin(math.radians(yaw) / 2)
    return [cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy]


class MavlinkOutput(StopsDaemon, unittest.TestCase):

    def test_messages_decode_with_the_scenario_attitude_signs_and_rates(self):
        port = free_udp_port()
        rates = dict(attitude_rate_hz=50, attitude_quaternion_rate_hz=25, highres_imu_rate_hz=10)
        # The listener is bound before the daemon starts (no datagram is refused); its
        # statistics skip the first 3 s (the start transient, see ANGLE_TOL_DEG) and cover
        # the next window_s.
        skip_s, window_s = 3.0, 4.0
        listener = Listener(port, skip_s + window_s + 1.0, skip_s)
        # No seed bias: uncompensated, it would tilt the estimate by bias * tau_s (0.18 deg).
        self.daemon = Daemon(sim=f'scenario = "rest"\nseed_bias = false\nroll_deg = {ROLL}\npitch_deg = {PITCH}',
                             socket_extra=mavlink_section(port, **rates))
        time.sleep(skip_s + window_s - 0.5)
        after = self.daemon.stats()  # while the listener still listens
        r = listener.result()

        self.assertEqual(r["crc_errors"], 0)
        self.assertEqual(r["v1"], 0, "MAVLink 1 frames")
        self.assertEqual(r["unknown"], 0)
        self.assertEqual(r["seq_gaps"], 0, "the sequence byte skipped (a datagram lost on loopback?)")
        self.assertEqual((r["sysid"], r["compid"]), (42, 200))  # configured, MAV_COMP_ID_IMU
        m = r["by_msgid"]
        for mid in ("0", "1", "30", "31", "105"):
            self.assertIn(mid, m, f"no message #{mid}")

        # Rates over each message's span of receive times, (count - 1) / span: the span
        # ends at whole periods, so it is exact to a message but for loopback jitter
        # (well under 5 % of a 20 ms period on an idle loop, a few % allowed).
        for mid, hz in (("30", 50), ("31", 25), ("105", 10), ("0", 1), ("1", 1)):
            n = m[mid]["count"]
            span_s = (int(m[mid]["last_ns"]) - int(m[mid]["first_ns"])) * 1e-9
            self.assertGreater(span_s, 2.5, f"#{mid}: {n} messages over {span_s} s")
            self.assertAlmostEqual((n - 1) / span_s, hz, delta=0.05 * hz + 1.0 / span_s,
                                   msg=f"#{mid}: {n} in {span_s:.3f} s at {hz} Hz")
        self.assertEqual(after["mavlink"]["refused"], 0)
        self.assertGreater(after["mavlink"]["datagrams_sent"], 0)

        hb = m["0"]
        self.assertEqual(hb["seen"]["autopilot"], [8])  # MAV_AUTOPILOT_INVALID
        self.assertEqual(hb["seen"]["system_status"], [4])  # MAV_STATE_ACTIVE
        st = m["1"]
        self.assertEqual(st["seen"]["onboard_control_sensors_present"], [3])  # gyro+accel, no mag
        self.assertEqual(st["seen"]["onboard_control_sensors_health"], [3])

        att = m["30"]["mean"]
        self.assertAlmostEqual(math.degrees(att["roll"]), ROLL, delta=ANGLE_TOL_DEG)
        self.assertAlmostEqual(math.degrees(att["pitch"]), PITCH, delta=ANGLE_TOL_DEG)
        # At rest: body rates are the compensated gyro, near zero (sim bias 0, noise).
        for k in ("rollspeed", "pitchspeed", "yawspeed"):
            self.assertLess(abs(att[k]), math.radians(0.05), k)

        q = m["31"]["last"]
        qv = [q["q1"], q["q2"], q["q3"], q["q4"]]
        self.assertAlmostEqual(sum(c * c for c in qv), 1.0, delta=1e-6)
        # Same attitude as ATTITUDE: compare with the quaternion of (roll, pitch, that yaw);
        # q and -q are the same rotation.
        want = quat_from_euler_deg(ROLL, PITCH, math.degrees(m["30"]["last"]["yaw"]))
        dot = abs(sum(a * b for a, b in zip(qv, want)))
        self.assertGreater(dot, math.cos(math.radians(0.2) / 2))

        imu = m["105"]["mean"]
        # Specific force at rest in FRD: f = -R^T g_ned, g_ned = (0, 0, +g0).
        f = (G0 * math.sin(math.radians(PITCH)),
             -G0 * math.sin(math.radians(ROLL)) * math.cos(math.radians(PITCH)),
             -G0 * math.cos(math.radians(ROLL)) * math.cos(math.radians(PITCH)))
        for k, want_f in zip(("xacc", "yacc", "zacc"), f):
            self.assertAlmostEqual(imu[k], want_f, delta=ACCEL_TOL, msg=k)
        self.assertEqual(m["105"]["seen"]["fields_updated"], [0x103F])
        self.assertAlmostEqual(imu["temperature"], 25.0, delta=1.0)  # the sim's default start_c

    def test_rates_are_the_scenarios_known_turn_rate(self):
        # A level board turning about the vertical at 30 deg/s (the sim's tumble with
        # rates [0, 0, 30]: yaw = 30 t, roll = pitch = 0): body rates p = q = 0, r = 30
        # deg/s. The rates are the compensated gyro: no seed bias, the rest estimator
        # idle (30 deg/s is far from rest), the motion estimator sees only the
        # horizontal axes. The sim's gyro noise (0.005 deg/s/sqrt(Hz)) averages over
        # >= 100 messages to well under 0.01 deg/s; its quantum (131 LSB per deg/s at
        # +-250) is 0.008 deg/s: 0.05 deg/s holds both; an axis swap or a sign is 30 off.
        port = free_udp_port()
        skip_s, window_s = 2.0, 3.0
        listener = Listener(port, skip_s + window_s + 1.0, skip_s)
        self.daemon = Daemon(sim='scenario = "tumble"\ntumble_rates_dps = [0.0, 0.0, 30.0]\n'
                                 'seed_bias = false',
                             socket_extra=mavlink_section(port, attitude_rate_hz=50,
                                                          attitude_quaternion_rate_hz=50,
                                                          highres_imu_rate_hz=0))
        time.sleep(skip_s + window_s - 0.5)
        r = listener.result()
        self.assertEqual(r["crc_errors"], 0)
        tol = math.radians(0.05)
        for mid in ("30", "31"):
            self.assertGreater(r["by_msgid"][mid]["count"], 100, mid)
            mean = r["by_msgid"][mid]["mean"]
            self.assertAlmostEqual(mean["rollspeed"], 0.0, delta=tol, msg=mid)
            self.assertAlmostEqual(mean["pitchspeed"], 0.0, delta=tol, msg=mid)
            self.assertAlmostEqual(mean["yawspeed"], math.radians(30.0), delta=tol, msg=mid)

    def test_heartbeat_is_critical_while_the_chip_is_absent(self):
        port = free_udp_port()
        listener = Listener(port, 5.0)
        self.daemon = Daemon(sim='scenario = "rest"\n[sensor.sim.faults]\nabsent = [1.5, 3.5]',
                             socket_extra=mavlink_section(port, attitude_rate_hz=0,
                                                          attitude_quaternion_rate_hz=0,
                                                          highres_imu_rate_hz=0,
                                                          heartbeat_rate_hz=4))
        r = listener.result()
        seen = r["by_msgid"]["0"]["seen"]["system_status"]
        self.assertIn(5, seen, "no MAV_STATE_CRITICAL heartbeat during the 2 s outage")
        self.assertIn(4, seen, "no MAV_STATE_ACTIVE heartbeat")
        health = r["by_msgid"]["1"]["seen"]["onboard_control_sensors_health"]
        self.assertIn(0, health)

    def test_a_target_nobody_listens_on_is_counted_and_never_delays_the_loop(self):
        port = free_udp_port()  # closed again: ICMP port unreachable for every datagram
        self.daemon = Daemon(sim='scenario = "rest"',
                             socket_extra=mavlink_section(port, attitude_rate_hz=200,
                                                          highres_imu_rate_hz=200))
        before = self.daemon.stats()
        time.sleep(3.0)
        after = self.daemon.stats()
        # Every other datagram at most is refused (the kernel reports one ICMP error per
        # send that follows it): 400 datagrams/s for 3 s give well over 100.
        self.assertGreater(after["mavlink"]["refused"] - before["mavlink"]["refused"], 100)
        self.assertEqual(after["mavlink"]["last_error"], os.strerror(111))  # ECONNREFUSED
        self.daemon.assert_no_overruns(self, before, after)
        c = self.daemon.client()
        self.assertEqual(c.request({"cmd": "get"}, "ATTITUDE")["class"], "ATTITUDE")
        c.close()

    def test_sys_status_names_a_magnetometer_that_references_the_heading(self):
        # [mag] on the simulator at rest (the field of test_attituded.py's MAG_SIM): the
        # heading is referenced, so SYS_STATUS has 3D gyro 1 | 3D accel 2 | 3D mag 4
        # present, enabled and healthy (common.xml MAV_SYS_STATUS_SENSOR).
        port = free_udp_port()
        listener = Listener(port, 4.0, 2.0)
        mag = ('\n[mag]\ndriver = "sim"\n[mag.sim]\nintensity_uT = 50.0\ndip_deg = 60.0\n'
               'noise_uT = 0.2\n')
        self.daemon = Daemon(sim='scenario = "rest"\nseed_bias = false',
                             socket_extra=mavlink_section(port, attitude_rate_hz=0,
                                                          attitude_quaternion_rate_hz=0,
                                                          highres_imu_rate_hz=0,
                                                          sys_status_rate_hz=4) + mag)
        st = listener.result()["by_msgid"]["1"]["seen"]
        self.assertEqual(st["onboard_control_sensors_present"], [7])
        self.assertEqual(st["onboard_control_sensors_enabled"], [7])
        self.assertEqual(st["onboard_control_sensors_health"], [7])

    def test_a_saturated_gyro_is_critical_and_unhealthy(self):
        # gyro_range_dps = 250 and a roll at 400 deg/s: the gyro's x axis reads full scale
        # on every sample (the socket flags each "saturated"). HEARTBEAT MAV_STATE_CRITICAL
        # (5), SYS_STATUS health without the gyro (1) and accel (2) bits: the flag does not
        # say which of the two clipped (common.xml: a cleared bit means unhealthy).
        port = free_udp_port()
        listener = Listener(port, 3.0, 1.0)

        class Range250(Daemon):
            def write_config(self, **kw):
                super().write_config(**kw)
                with open(self.config) as f:
                    text = f.read()
                with open(self.config, "w") as f:
                    f.write(text.replace("[sensor]\n", "[sensor]\ngyro_range_dps = 250\n", 1))

        self.daemon = Range250(sim='scenario = "tumble"\ntumble_rates_dps = [400.0, 0.0, 0.0]',
                               socket_extra=mavlink_section(port, attitude_rate_hz=0,
                                                            attitude_quaternion_rate_hz=0,
                                                            highres_imu_rate_hz=0,
                                                            heartbeat_rate_hz=4,
                                                            sys_status_rate_hz=4))
        r = listener.result()
        self.assertIn("saturated", self.daemon.attitude()["flags"])
        self.assertEqual(r["by_msgid"]["0"]["seen"]["system_status"], [5])
        self.assertEqual(r["by_msgid"]["1"]["seen"]["onboard_control_sensors_health"], [0])


if __name__ == "__main__":
    unittest.main(verbosity=2)
