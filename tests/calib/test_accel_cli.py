# SPDX-License-Identifier: MIT
"""attitudectl accel-fit / accel-calibrate and the [accel] section, from the command line.

Offline: synthetic recordings with a closed-form truth (the board still on each face,
raw = scale * a + offset + white noise), the fit written beside kept [gyro.*] tables,
bad input (NaN, five faces, motion only, the output being the input), and replay
applying the calibration. Daemon: the real attituded on its simulator visiting six
faces with a known offset and scale, the guided calibration end to end with --reload,
STATS reporting it, and a bad [accel] refused by reload with the old settings kept.

Noise bound: with faces along the axes the fit is offset_i = (m+ + m-) / 2 and
scale_i = (m+ - m-) / 2 of the two pose means on axis i, each of std sigma / sqrt(2 N).
"""
import math
import os
import random
import shutil
import statistics
import subprocess
import tempfile
import time
import tomllib
import unittest

import attituded_harness as harness

ATTITUDECTL = harness.ATTITUDECTL
HEADER = "t_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps,temp_c\n"
RATE_HZ = 200.0
SIGMA_G = 0.004
OFFSET = (0.045, -0.032, 0.071)
SCALE = (1.021, 0.984, 1.012)
FACES = {"+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0),
         "+z": (0, 0, 1), "-z": (0, 0, -1)}


def ctl(*args, timeout=120):
    return subprocess.run([ATTITUDECTL] + [str(a) for a in args], capture_output=True, text=True,
                          timeout=timeout)


def write_faces(path, faces, dwell_s=3.0, move_s=1.0, seed=1, nan_at=None, scales=(SCALE,)):
    """Still dwell_s on each face (gravity up along it), a linear sweep between them; the
    faces visited once per entry of scales, the chip reading with that scale."""
    rnd = random.Random(seed)
    rows, t = [], 0.0
    scale = SCALE

    def emit(up, rate):
        nonlocal t
        a = [scale[i] * up[i] + OFFSET[i] + rnd.gauss(0, SIGMA_G) for i in range(3)]
        g = [rate + rnd.gauss(0, 0.07), rnd.gauss(0, 0.07), rnd.gauss(0, 0.07)]
        rows.append("%.6f,%.6f,%.6f,%.6f,%.4f,%.4f,%.4f,25.0" % (t, *a, *g))
        t += 1.0 / RATE_HZ

    visits = [(sc, name) for sc in scales for name in faces]
    faces = [name for _, name in visits]
    for k, (scale, name) in enumerate(visits):
        up = FACES[name]
        for _ in range(int(dwell_s * RATE_HZ)):
            emit(up, 0.0)
        if k + 1 < len(faces):
            nxt = FACES[faces[k + 1]]
            n = int(move_s * RATE_HZ)
            for i in range(n):
                u = i / n
                v = [up[j] * (1 - u) + nxt[j] * u for j in range(3)]
                norm = math.sqrt(sum(x * x for x in v)) or 1.0
                emit([x / norm for x in v], 90.0)
    if nan_at is not None:
        parts = rows[nan_at].split(",")
        parts[2] = "nan"
        rows[nan_at] = ",".join(parts)
    with open(path, "w") as f:
        f.write(HEADER + "\n".join(rows) + "\n")


def load(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def slurp(path):
    with open(path) as f:
        return f.read()


# sigma / sqrt(2 N), N >= 400 samples a pose (3 s at 200 Hz less the guard windows); 5x.
BOUND = 5 * SIGMA_G / math.sqrt(2 * 400)
ALL = ["+z", "+x", "+y", "-z", "-x", "-y"]


class Offline(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="accel-cli-")
        self.addCleanup(shutil.rmtree, self.dir, True)
        self.six = self.path("six.csv")
        write_faces(self.six, ALL)

    def path(self, name):
        return os.path.join(self.dir, name)

    def test_fit_recovers_offset_and_scale(self):
        out = self.path("fit.toml")
        r = ctl("accel-fit", "--input", self.six, "--output", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("+x up 1, -x up 1, +y up 1, -y up 1, +z up 1, -z up 1", r.stdout)
        self.assertIn("residual", r.stdout)
        acc = load(out)["accel"]
        for i in range(3):
            self.assertAlmostEqual(acc["offset"][i], OFFSET[i], delta=BOUND)
            self.assertAlmostEqual(acc["scale"][i], SCALE[i], delta=BOUND)
        self.assertNotIn("gyro", load(out))
        self.assertEqual([f for f in os.listdir(self.dir) if ".tmp" in f or ".part" in f], [])

    def test_six_faces_alone_say_the_fit_has_no_redundancy(self):
        r = ctl("accel-fit", "--input", self.six, "--output", self.path("fit.toml"))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("6 poses for 6 unknowns: the fit has no redundancy", r.stderr)
        self.assertNotIn("warning", r.stderr)

    def test_two_visits_that_disagree_are_warned_and_two_that_agree_are_not(self):
        # The second visit reads x 5 % larger: its +x and -x poses are off |a| = 1 by
        # about 50 mg, the fit splits that: a residual of the order of 14 mg rms, far above
        # the 4 mg per-sample noise (SIGMA_G). Two visits with the same scale leave
        # the pose means' noise, sigma / sqrt(N) with N >= 400: 0.2 mg, under it.
        other = (SCALE[0] * 1.05, SCALE[1], SCALE[2])
        for scales, warned in (((SCALE, other), True), ((SCALE, SCALE), False)):
            with self.subTest(warned=warned):
                src = self.path("twice.csv")
                write_faces(src, ALL, scales=scales)
                r = ctl("accel-fit", "--input", src, "--output", self.path("fit.toml"))
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertIn("+x up 2, -x up 2", r.stdout)
                self.assertNotIn("no redundancy", r.stderr)
                if warned:
                    self.assertRegex(r.stderr, r"warning: residual rms \d+\.\d+ mg is above the "
                                     r"samples' own noise \(4\.\d+ mg rms\)")
                else:
                    self.assertNotIn("warning", r.stderr)

    def test_an_output_of_dash_is_standard_output(self):
        # As for replay: the file on stdout (the report then on stderr), no file named "-".
        with open(self.six) as src:
            r = subprocess.run([ATTITUDECTL, "accel-fit", "--input", "-", "--output", "-"],
                               stdin=src, capture_output=True, text=True, timeout=120, cwd=self.dir)
        self.assertEqual(r.returncode, 0, r.stderr)
        acc = tomllib.loads(r.stdout)["accel"]
        for i in range(3):
            self.assertAlmostEqual(acc["scale"][i], SCALE[i], delta=BOUND)
        self.assertIn("residual", r.stderr)
        self.assertIn("wrote standard output", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "-")))

    def test_existing_gyro_tables_are_kept(self):
        out = self.path("unit.toml")
        gyro = "[gyro.x]\npoly = [0.177127, -0.0029455]\nt_min = 16.0\nt_max = 71.0\n"
        with open(out, "w") as f:
            f.write(gyro)
        r = ctl("accel-fit", "--input", self.six, "--output", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        doc = load(out)
        self.assertEqual(doc["gyro"]["x"]["poly"], [0.177127, -0.0029455])
        self.assertEqual(doc["gyro"]["x"]["t_max"], 71.0)
        self.assertIn("accel", doc)
        # And the gyro fit keeps the [accel] section in turn.
        flat = self.path("flat.csv")
        with open(flat, "w") as f:
            f.write(HEADER)
            for k in range(4000):
                temp = 20.0 + 20.0 * k / 4000
                f.write("%.3f,0,0,1,%.5f,0,0,%.4f\n" % (k / 200, 0.01 * temp, temp))
        r = ctl("fit", "--input", flat, "--output", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        doc2 = load(out)
        # ... and adds the offset drift of the level rest (none here: exactly 0 g on x, y).
        drift = doc2["accel"].pop("temp")
        self.assertEqual(doc2["accel"], doc["accel"])
        self.assertAlmostEqual(doc["accel"]["temp_c"], 25.0, delta=1e-9)  # the poses' temperature
        self.assertEqual(drift["x"], [0.0, 0.0])
        self.assertAlmostEqual(doc2["gyro"]["x"]["poly"][1], 0.01, delta=1e-4)
        # A new six-face fit keeps the drift (relative: it now holds from the new temp_c).
        r = ctl("accel-fit", "--input", self.six, "--output", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(load(out)["accel"]["temp"], drift)

    def test_nan_names_the_line_and_writes_nothing(self):
        bad = self.path("nan.csv")
        write_faces(bad, ALL, nan_at=1234)
        out = self.path("nan.toml")
        r = ctl("accel-fit", "--input", bad, "--output", out)
        self.assertEqual(r.returncode, 1)
        self.assertIn("%s:%d" % (bad, 1236), r.stderr)  # header is line 1, row 0 line 2
        self.assertIn("not written", r.stderr)
        self.assertFalse(os.path.exists(out))

    def test_five_faces_names_the_missing_one(self):
        five = self.path("five.csv")
        write_faces(five, ["+z", "+x", "+y", "-x", "-y"])
        out = self.path("five.toml")
        with open(out, "w") as f:
            f.write("# old\n")
        r = ctl("accel-fit", "--input", five, "--output", out)
        self.assertEqual(r.returncode, 1)
        self.assertIn("missing: -z up", r.stderr)
        self.assertEqual(slurp(out), "# old\n")

    def test_motion_only(self):
        moving = self.path("moving.csv")
        with open(moving, "w") as f:
            f.write(HEADER)
            for k in range(2000):
                a = k / 200 * math.pi / 2
                f.write("%.3f,%.5f,0,%.5f,0,90,0,25\n" % (k / 200, math.sin(a), math.cos(a)))
        out = self.path("moving.toml")
        r = ctl("accel-fit", "--input", moving, "--output", out)
        self.assertEqual(r.returncode, 1)
        self.assertIn("0 still pose(s)", r.stderr)
        self.assertIn("2000 in motion", r.stderr)
        self.assertFalse(os.path.exists(out))

    def test_output_is_the_input(self):
        r = ctl("accel-fit", "--input", self.six, "--output", self.six)
        self.assertEqual(r.returncode, 2)
        self.assertIn("refusing to overwrite an input", r.stderr)

    def test_invalid_existing_output_is_not_overwritten(self):
        out = self.path("broken.toml")
        with open(out, "w") as f:
            f.write("[gyro.x]\npoly = [1]\n")
        r = ctl("accel-fit", "--input", self.six, "--output", out)
        self.assertEqual(r.returncode, 1)
        self.assertIn("not overwritten", r.stderr)
        self.assertEqual(slurp(out), "[gyro.x]\npoly = [1]\n")

    def test_replay_applies_the_calibration(self):
        # A level board (roll180: chip z up) whose chip x reads a 0.05 g offset: the
        # accel-only pitch is atan2(0.05, 1) = 2.862 deg off uncalibrated, 0 calibrated.
        rec = self.path("level.csv")
        with open(rec, "w") as f:
            f.write(HEADER)
            for k in range(400):
                f.write("%.3f,0.05,0,1,0,0,0,25\n" % (k / 200))
        cal = self.path("level_cal.toml")
        with open(cal, "w") as f:
            f.write("[accel]\noffset = [0.05, 0, 0]\nscale = [1, 1, 1]\n")
        cfg_with, cfg_without = self.path("with.toml"), self.path("without.toml")
        with open(cfg_with, "w") as f:
            f.write('[tempcal]\nfile = "level_cal.toml"\n')
        with open(cfg_without, "w") as f:
            f.write("")

        def last_acc_pitch(cfg):
            r = ctl("replay", "--input", rec, "--output", "-", "--config", cfg)
            self.assertEqual(r.returncode, 0, r.stderr)
            return float(r.stdout.splitlines()[-1].split(",")[6])

        self.assertAlmostEqual(abs(last_acc_pitch(cfg_without)), math.degrees(math.atan2(0.05, 1)),
                               delta=0.01)
        self.assertAlmostEqual(last_acc_pitch(cfg_with), 0.0, delta=0.01)
        with open(cal, "w") as f:
            f.write("[accel]\noffset = [0.05, 0, 0]\nscale = [1, 0, 1]\n")
        r = ctl("replay", "--input", rec, "--output", "-", "--config", cfg_with)
        self.assertEqual(r.returncode, 1)
        self.assertIn("level_cal.toml:3: accel.scale[1]: 0 is outside", r.stderr)


SIM_OFFSET = (-0.04, -0.03, 0.06)
SIM_SCALE = (1.03, 0.98, 1.015)
SIM_CROSS = (0.015, -0.01, 0.02)  # xy, xz, yz: within the MPU-6050's +-2 % cross-axis
SIM_CORNERS = 4                   # tilted rests after the faces: roll 45, -135, -45, 135, pitch 35
SIM_FACES = """scenario = "faces"
face_dwell_s = 6.0
face_move_s = 1.5
face_corners = %d
seed_bias = false
accel_offset_g = [%g, %g, %g]
accel_scale = [%g, %g, %g]
accel_cross = [%g, %g, %g]""" % ((SIM_CORNERS,) + SIM_OFFSET + SIM_SCALE + SIM_CROSS)


def sim_sensitivity():
    """S of the simulated chip (reads S a + offset), rows."""
    (sx, sy, sz), (xy, xz, yz) = SIM_SCALE, SIM_CROSS
    return [[sx, xy, xz], [xy, sy, yz], [xz, yz, sz]]


def inverse3(m):
    """3x3 inverse by cofactors."""
    (a, b, c), (d, e, f), (g, h, i) = m
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    cof = [[e * i - f * h, c * h - b * i, b * f - c * e],
           [f * g - d * i, a * i - c * g, c * d - a * f],
           [d * h - e * g, b * g - a * h, a * e - b * d]]
    return [[x / det for x in row] for row in cof]


def chip_up_at(roll_deg, pitch_deg):
    """Unit specific force on the chip axes at rest (FRD body, mounting roll180)."""
    r, p = math.radians(roll_deg), math.radians(pitch_deg)
    f_body = (math.sin(p), -math.sin(r) * math.cos(p), -math.cos(r) * math.cos(p))
    return (f_body[0], -f_body[1], -f_body[2])


def mean_norm(client, cls, n=200):
    client.send({"cmd": "raw" if cls == "RAW" else "watch", "rate_hz": 200})
    ms = [client.next_of(cls) for _ in range(n)]
    client.send({"cmd": "raw" if cls == "RAW" else "watch", "enable": False})
    return statistics.mean(math.sqrt(sum(x * x for x in m["accel"])) for m in ms)


class Daemon(unittest.TestCase):
    def test_guided_calibration_on_the_simulator(self):
        d = harness.Daemon(sim=SIM_FACES, tempcal='file = "cal.toml"')
        self.addCleanup(shutil.rmtree, d.dir, True)
        self.addCleanup(d.stop)
        cal = os.path.join(d.dir, "cal.toml")
        s0 = d.stats()
        # Six faces of 6 s dwell and 1.5 s turns: 45 s. A RAW gap of more than one 0.25 s
        # window restarts a still stretch (accel_fit.cpp); the 6 s dwell leaves room for
        # that: in one CI-like run the loop missed ~340 periods in 60 s (204 gaps).
        # Then four tilted rests (30 s more): with them the fit takes the cross-axis terms.
        r = ctl("--socket", d.sock, "accel-calibrate", "--output", cal, "--dwell", 2.5,
                "--tilted", SIM_CORNERS, "--max-duration", 110, "--reload", timeout=140)
        s1 = d.stats()
        bad, why = d.witness.unexplained(s0, s1, d.overrun_events())
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr + "\nloop overruns +%d, socket dropped +%d; "
                         "unwitnessed: %s %s" % (s1["loop"]["overruns"] - s0["loop"]["overruns"],
                                                 s1["socket"]["dropped_messages"] - s0["socket"]["dropped_messages"],
                                                 bad, why))
        self.assertIn("Rest the board on each of its six faces", r.stderr)
        self.assertIn("all six faces and the tilted poses collected", r.stderr)
        self.assertIn("model: offset and symmetric 3x3", r.stdout, r.stderr[-3000:])
        self.assertIn("MOTION", r.stderr)  # the turns between faces were seen and left out
        self.assertIn("reloaded", r.stderr)
        # The sim's noise: 0.4 mg/sqrt(Hz) through the 44 Hz low-pass, RAW samples 5 ms
        # apart (harness.sim_mean_sigma), plus the 2 g range's LSB (1/16384 g) / sqrt(12);
        # N >= 350 a face (2.5 s less the two guard windows and the window alignment),
        # offset and scale from two faces; 5 sigma.
        mean_sigma = math.hypot(harness.sim_mean_sigma(0.0004, harness.SIM_ACCEL_BW_HZ, 0.005, 2 * 350),
                                (1 / 16384) / math.sqrt(12 * 2 * 350))
        # Ten poses for nine unknowns: each estimate rests on about two pose means, and
        # the cross terms on the four corners, whose norms move by 2/3 of a term; twice the
        # two-face bound.
        bound = 2 * 5 * mean_sigma
        acc = load(cal)["accel"]
        self.assertNotIn("scale", acc)
        expected = inverse3(sim_sensitivity())  # M = S^-1, symmetric as S is
        for i in range(3):
            self.assertAlmostEqual(acc["offset"][i], SIM_OFFSET[i], delta=bound)
            for k in range(3):
                self.assertAlmostEqual(acc["matrix"][i][k], expected[i][k], delta=bound,
                                       msg="matrix[%d][%d]" % (i, k))
        st = d.stats()["tempcal"]
        self.assertTrue(st["loaded"])
        self.assertFalse(st["gyro"])
        self.assertEqual(st["accel"]["offset_g"], acc["offset"])
        self.assertEqual(st["accel"]["matrix"], acc["matrix"])
        self.assertEqual(st["accel"]["temp_c"], acc["temp_c"])  # the poses' chip temperature
        # At rest on the last corner (roll 135, pitch 35) the raw chip accel is S u + offset,
        # off 1 g by more than 0.02 g; calibrated, 1 g within the bound (2 x for the
        # 200-sample mean).
        u = chip_up_at(135, 35)
        s = sim_sensitivity()
        raw_expected = math.sqrt(sum((sum(s[i][k] * u[k] for k in range(3)) + SIM_OFFSET[i]) ** 2
                                     for i in range(3)))
        self.assertGreater(abs(raw_expected - 1.0), 0.02)
        c = d.client()
        raw = mean_norm(c, "RAW")
        self.assertAlmostEqual(raw, raw_expected, delta=0.002)
        self.assertAlmostEqual(mean_norm(c, "ATTITUDE"), 1.0, delta=2 * bound + 0.001)

        # A bad [accel] is refused by reload, naming file, key and value; the old one stays.
        with open(cal, "w") as f:
            f.write("[accel]\noffset = [0.5, 0, 0]\nscale = [1, 1, 1]\n")
        reply = c.request({"cmd": "reload"}, "ERROR")
        self.assertIn("reload refused, old settings kept", reply["message"])
        self.assertIn("cal.toml:2: accel.offset[0]: 0.5 is outside [-0.2, 0.2]", reply["message"])
        self.assertEqual(d.stats()["tempcal"]["accel"]["offset_g"], acc["offset"])
        c.close()

    def test_no_daemon(self):
        r = ctl("--socket", "/nonexistent/attituded.sock", "accel-calibrate", "--output",
                os.path.join(tempfile.gettempdir(), "never.toml"))
        self.assertEqual(r.returncode, 3, r.stderr)


def mean_attitude(client, n=100):
    """Mean body accel and filter roll, pitch of n ATTITUDE lines at 50 Hz."""
    client.send({"cmd": "watch", "rate_hz": 50})
    ms = [client.next_of("ATTITUDE") for _ in range(n)]
    client.send({"cmd": "watch", "enable": False})
    acc = [statistics.mean(m["accel"][i] for m in ms) for i in range(3)]
    return acc, statistics.mean(m["roll"] for m in ms), statistics.mean(m["pitch"] for m in ms)


class Level(unittest.TestCase):
    """attitudectl level on the simulator: the body rests at roll 2.5, pitch -1.5 deg (the
    sensor sits that much off the level vehicle); the trim is that tilt, closed form."""
    ROLL, PITCH = 2.5, -1.5

    def daemon(self, sim):
        d = harness.Daemon(sim=sim, tempcal='file = "cal.toml"')
        self.addCleanup(shutil.rmtree, d.dir, True)
        self.addCleanup(d.stop)
        return d, os.path.join(d.dir, "cal.toml")

    def test_level_measures_the_tilt_and_the_daemon_then_reads_level(self):
        d, cal = self.daemon('scenario = "rest"\nroll_deg = %g\npitch_deg = %g' % (self.ROLL, self.PITCH))
        r = ctl("--socket", d.sock, "level", "--output", cal, "--duration", 3, "--reload", timeout=60)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("reloaded", r.stderr)
        # 3 s of every 200 Hz sample: the sim's accel noise through its 44 Hz low-pass
        # averages to sigma (g, i.e. rad of tilt); 5 sigma.
        trim_sigma = harness.sim_mean_sigma(0.0004, harness.SIM_ACCEL_BW_HZ, 0.005, 600)
        bound_deg = math.degrees(5 * trim_sigma)
        lv = load(cal)["level"]
        self.assertAlmostEqual(lv["roll_deg"], self.ROLL, delta=bound_deg)
        self.assertAlmostEqual(lv["pitch_deg"], self.PITCH, delta=bound_deg)
        self.assertEqual(d.stats()["tempcal"]["level"], {"roll_deg": lv["roll_deg"], "pitch_deg": lv["pitch_deg"]})
        # The trim applies from the reload on: the body accel reads (0, 0, -1) g, off by the
        # trim's error and this mean's noise (100 samples 20 ms apart), 5 sigma; the filter,
        # after 5 of its 1.75 s time constants, level (0.6 % of the 2.9 deg is left).
        time.sleep(9)
        c = d.client()
        acc, roll, pitch = mean_attitude(c)
        c.close()
        mean_sigma = harness.sim_mean_sigma(0.0004, harness.SIM_ACCEL_BW_HZ, 0.02, 100)
        acc_bound = 5 * math.hypot(trim_sigma, mean_sigma)
        self.assertLess(abs(acc[0]), acc_bound, acc)
        self.assertLess(abs(acc[1]), acc_bound, acc)
        # z: this mean's noise alone (0.33 mg; the trim's error moves it by its cosine,
        # under 1e-7 g), 5 sigma. A trim applied twice reads -cos(5.8 deg), 5 mg off.
        self.assertAlmostEqual(acc[2], -1.0, delta=5 * mean_sigma)
        self.assertLess(abs(roll), 0.02 + math.degrees(acc_bound))
        self.assertLess(abs(pitch), 0.02 + math.degrees(acc_bound))
        # Again, with the trim in place: the measurement is taken back through it, so
        # the same trim comes out (not a second trim on top of the first).
        r = ctl("--socket", d.sock, "level", "--output", cal, "--duration", 3, timeout=60)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        again = load(cal)["level"]
        self.assertAlmostEqual(again["roll_deg"], self.ROLL, delta=bound_deg)
        self.assertAlmostEqual(again["pitch_deg"], self.PITCH, delta=bound_deg)

    def test_motion_and_a_mounting_sized_tilt_write_nothing(self):
        d, cal = self.daemon('scenario = "tilt"\ntilt_amplitude_deg = 10\ntilt_period_s = 4')
        with open(cal, "w") as f:
            f.write("[level]\nroll_deg = 1.0\npitch_deg = 1.0\n")
        before = slurp(cal)
        r = ctl("--socket", d.sock, "level", "--output", cal, "--duration", 2, timeout=60)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertIn("the vehicle moved", r.stderr)
        self.assertEqual(slurp(cal), before)
        d2, cal2 = self.daemon('scenario = "rest"\nroll_deg = 30')
        r = ctl("--socket", d2.sock, "level", "--output", cal2, "--duration", 2, timeout=60)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertIn("a mounting, not a trim: set sensor.rotation", r.stderr)
        self.assertFalse(os.path.exists(cal2))


if __name__ == "__main__":
    unittest.main()
