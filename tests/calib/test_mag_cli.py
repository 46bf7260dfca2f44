# SPDX-License-Identifier: MIT
"""attitudectl mag-fit / mag-calibrate and the [mag] section, from the command line.

Synthetic recordings with a closed-form truth: the board turns through orientations
(directions u of the field in the chip frame), the chip reads m = W^-1 (R u) + b + white
noise of SIGMA_UT per axis at half the IMU rate (the other rows leave the mag cells
empty). The fit must return b, W (det W = 1) and R, written into [mag] beside the kept
[gyro.*] and [accel] tables; bad input writes nothing and names the file and line.

Noise bound (as tests/calib/test_mag_fit.cpp): the centre's standard error is
SIGMA sqrt(3 / N) per axis (times |W^-1|), W's terms (SIGMA / R) sqrt(15 / N); five of them.

Daemon: the real attituded on its simulator, the body tumbling through all orientations
(scenario "tumble") with a simulated HMC5883L behind known hard and soft iron;
mag-calibrate end to end with --reload, and refused by a daemon without a magnetometer.
"""
import math
import os
import random
import shutil
import subprocess
import tempfile
import tomllib
import unittest

import attituded_harness as harness
from test_accel_cli import ctl, inverse3, load, slurp

HEADER_MAG = "t_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps,temp_c,mx_uT,my_uT,mz_uT\n"
HEADER_IMU = "t_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps,temp_c\n"
SIGMA_UT = 0.3
R_UT = 48.0
B_UT = (35.0, -120.0, 60.0)
S = [[0.95, 0.03, 0.0], [0.03, 1.06, -0.02], [0.0, -0.02, 1.0]]
DET_S = (S[0][0] * (S[1][1] * S[2][2] - S[1][2] * S[2][1])
         - S[0][1] * (S[1][0] * S[2][2] - S[1][2] * S[2][0])
         + S[0][2] * (S[1][0] * S[2][1] - S[1][1] * S[2][0]))
W_INV = [[x / DET_S ** (1 / 3) for x in row] for row in S]  # det 1, symmetric
W = inverse3(W_INV)
N_FIELD = 2000


def uniform(rnd):
    while True:
        v = [rnd.gauss(0, 1) for _ in range(3)]
        n = math.sqrt(sum(x * x for x in v))
        if n > 1e-3:
            return [x / n for x in v]


def write_turns(path, directions, w_inv=W_INV, b=B_UT, header=HEADER_MAG, bad_at=None, seed=3):
    """Two IMU rows per field sample, the second with empty mag cells."""
    rnd = random.Random(seed)
    rows = []
    for k, u in enumerate(directions):
        m = [sum(w_inv[i][j] * R_UT * u[j] for j in range(3)) + b[i] + rnd.gauss(0, SIGMA_UT)
             for i in range(3)]
        t = 2 * k * 0.01
        rows.append("%.3f,0,0,1,0,0,0,25,%.4f,%.4f,%.4f" % (t, *m))
        rows.append("%.3f,0,0,1,0,0,0,25,,," % (t + 0.01))
    if bad_at is not None:
        parts = rows[bad_at].split(",")
        parts[9] = "nan"
        rows[bad_at] = ",".join(parts)
    with open(path, "w") as f:
        f.write(header + "\n".join(rows) + "\n")


class Offline(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="mag-cli-")
        self.addCleanup(shutil.rmtree, self.dir, True)
        rnd = random.Random(5)
        self.turns = self.path("turns.csv")
        write_turns(self.turns, [uniform(rnd) for _ in range(N_FIELD)])

    def path(self, name):
        return os.path.join(self.dir, name)

    def test_fit_recovers_hard_and_soft_iron_and_keeps_the_other_sections(self):
        out = self.path("unit.toml")
        with open(out, "w") as f:
            f.write("[gyro.x]\npoly = [0.177127, -0.0029455]\nt_min = 16.0\nt_max = 71.0\n"
                    "[accel]\noffset = [0.01, 0, 0]\nscale = [1, 1, 1]\n")
        r = ctl("mag-fit", "--input", self.turns, "--output", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("4000 rows, 2000 with a field sample", r.stderr)
        self.assertIn("samples 2000, coverage", r.stdout)
        self.assertIn("model: ellipsoid (hard and soft iron)", r.stdout)
        self.assertIn("its other sections kept", r.stderr)
        doc = load(out)
        self.assertEqual(doc["gyro"]["x"]["poly"], [0.177127, -0.0029455])
        self.assertEqual(doc["accel"]["offset"], [0.01, 0, 0])
        mag = doc["mag"]
        norm_w_inv = math.sqrt(sum(x * x for row in W_INV for x in row))
        b_bound = 5 * SIGMA_UT * math.sqrt(3 / N_FIELD) * norm_w_inv
        w_bound = 5 * SIGMA_UT / R_UT * math.sqrt(15 / N_FIELD)
        for i in range(3):
            self.assertAlmostEqual(mag["offset_uT"][i], B_UT[i], delta=b_bound)
            for j in range(3):
                self.assertAlmostEqual(mag["soft_iron"][i][j], W[i][j], delta=w_bound)
        self.assertAlmostEqual(mag["field_uT"], R_UT, delta=R_UT * w_bound * 2)
        self.assertGreater(mag["residual_uT"], 0.8 * SIGMA_UT)
        self.assertLess(mag["residual_uT"], 1.25 * SIGMA_UT)
        self.assertEqual([f for f in os.listdir(self.dir) if ".tmp" in f], [])
        # The file the fit wrote is one the daemon's loader accepts (replay loads it).
        cfg = self.path("cfg.toml")
        with open(cfg, "w") as f:
            f.write('[tempcal]\nfile = "unit.toml"\n')
        r = ctl("replay", "--input", self.turns, "--output", os.path.join(self.dir, "replay.csv"), "--config", cfg)
        self.assertEqual(r.returncode, 0, r.stderr)

    def test_an_output_of_dash_is_standard_output(self):
        # As for replay: the [mag] section on stdout (the report on stderr), no file "-".
        r = subprocess.run([harness.ATTITUDECTL, "mag-fit", "--input", self.turns, "--output", "-"],
                           capture_output=True, text=True, timeout=120, cwd=self.dir)
        self.assertEqual(r.returncode, 0, r.stderr)
        mag = tomllib.loads(r.stdout)["mag"]
        self.assertAlmostEqual(mag["field_uT"], R_UT, delta=0.01 * R_UT)
        self.assertIn("samples 2000, coverage", r.stderr)
        self.assertIn("wrote standard output", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "-")))

    def test_a_field_far_from_the_earths_is_refused_unless_the_user_says_so(self):
        # The same turns in a field of 0.005 uT radius (the fields scaled by 1e-4): no
        # place on Earth (22 to 67 uT); --any-field takes it.
        rnd = random.Random(5)
        src = self.path("tiny.csv")
        write_turns(src, [uniform(rnd) for _ in range(N_FIELD)])
        with open(src) as f:
            rows = f.read().splitlines()
        scaled = [rows[0]]
        for row in rows[1:]:
            p = row.split(",")
            if p[8]:
                p[8:11] = ["%.9g" % (float(x) * 1e-4) for x in p[8:11]]
            scaled.append(",".join(p))
        with open(src, "w") as f:
            f.write("\n".join(scaled) + "\n")
        out = self.path("tiny.toml")
        r = ctl("mag-fit", "--input", src, "--output", out)
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("is not the Earth's", r.stderr)
        self.assertFalse(os.path.exists(out))
        r = ctl("mag-fit", "--input", src, "--output", out, "--any-field")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertAlmostEqual(load(out)["mag"]["field_uT"], R_UT * 1e-4, delta=0.01 * R_UT * 1e-4)

    def test_one_rotation_axis_is_refused_and_nothing_written(self):
        # Yaw turns of a level board: the field keeps its 60 deg dip, a cone about z.
        i = math.radians(60)
        cone = [[math.cos(i) * math.cos(a), math.cos(i) * math.sin(a), math.sin(i)]
                for a in (2 * math.pi * k / 1000 for k in range(1000))]
        rec = self.path("yaw.csv")
        write_turns(rec, cone)
        out = self.path("yaw.toml")
        with open(out, "w") as f:
            f.write("# old\n")
        r = ctl("mag-fit", "--input", rec, "--output", out)
        self.assertEqual(r.returncode, 1)
        self.assertIn("%s: cannot fit: coverage" % rec, r.stderr)
        self.assertIn("not about one axis", r.stderr)
        self.assertIn("not written", r.stderr)
        self.assertEqual(slurp(out), "# old\n")

    def test_partial_coverage_writes_the_hard_iron_alone(self):
        rnd = random.Random(9)
        band = []
        while len(band) < N_FIELD:
            u = uniform(rnd)
            if abs(u[2]) < 0.5:
                band.append(u)
        ident = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
        rec = self.path("band.csv")
        write_turns(rec, band, w_inv=ident)
        out = self.path("band.toml")
        r = ctl("mag-fit", "--input", rec, "--output", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("model: sphere (hard iron only)", r.stdout)
        mag = load(out)["mag"]
        self.assertEqual(mag["soft_iron"], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
        # The band's mean u_z^2 is 1/12: z is less well determined than x and y.
        self.assertAlmostEqual(mag["offset_uT"][0], B_UT[0],
                               delta=5 * SIGMA_UT * math.sqrt(3 / N_FIELD))
        self.assertAlmostEqual(mag["offset_uT"][2], B_UT[2],
                               delta=5 * SIGMA_UT * math.sqrt(12 / N_FIELD))

    def test_a_recording_without_the_mag_columns(self):
        rec = self.path("imu.csv")
        with open(rec, "w") as f:
            f.write(HEADER_IMU + "0.000,0,0,1,0,0,0,25\n0.005,0,0,1,0,0,0,25\n")
        out = self.path("imu.toml")
        r = ctl("mag-fit", "--input", rec, "--output", out)
        self.assertEqual(r.returncode, 1)
        self.assertIn("%s:1: no mx_uT,my_uT,mz_uT columns" % rec, r.stderr)
        self.assertFalse(os.path.exists(out))

    def test_a_bad_cell_names_the_file_line_and_column(self):
        rnd = random.Random(5)
        rec = self.path("nan.csv")
        write_turns(rec, [uniform(rnd) for _ in range(500)], bad_at=300)
        out = self.path("nan.toml")
        r = ctl("mag-fit", "--input", rec, "--output", out)
        self.assertEqual(r.returncode, 1)
        # The header is line 1, row 0 line 2.
        self.assertIn("%s:302: field 10 my_uT is not finite" % rec, r.stderr)
        self.assertIn("not written", r.stderr)
        self.assertFalse(os.path.exists(out))

    def test_output_is_the_input_and_an_invalid_output(self):
        r = ctl("mag-fit", "--input", self.turns, "--output", self.turns)
        self.assertEqual(r.returncode, 2)
        self.assertIn("refusing to overwrite an input", r.stderr)
        out = self.path("broken.toml")
        with open(out, "w") as f:
            f.write("[mag]\noffset_uT = [0, 0, 0]\n")
        r = ctl("mag-fit", "--input", self.turns, "--output", out)
        self.assertEqual(r.returncode, 1)
        self.assertIn("mag.soft_iron: missing", r.stderr)
        self.assertIn("not overwritten", r.stderr)
        self.assertEqual(slurp(out), "[mag]\noffset_uT = [0, 0, 0]\n")


# The simulated magnetometer ([mag.sim], drivers/sim/mag_field.hpp): raw = S B + b in the
# MPU-6050 chip frame, B the earth's field (50 uT) seen from the tumbling body, plus
# SIM_NOISE_UT per axis; the HMC5883L at 1.3 Ga reads 1090 LSb/G, so 0.0917 uT steps
# (LSb / sqrt(12) of rounding noise). A calibration recovers offset = b and W = S^-1,
# which the fit scales to det W = 1: W = det(S)^(1/3) S^-1 (S symmetric, as W is), and
# R = 50 det(S)^(1/3).
SIM_B_UT = (25.0, -40.0, 15.0)
SIM_S = [[1.08, 0.04, -0.02], [0.04, 0.93, 0.03], [-0.02, 0.03, 1.0]]
SIM_NOISE_UT = 0.2
SIM_F_UT = 50.0
SIM_MAG = ('\n[mag]\ndriver = "sim"\n[mag.sim]\nintensity_uT = %g\ndip_deg = 60.0\n'
           'hard_iron_uT = [%g, %g, %g]\nsoft_iron = [%s]\nnoise_uT = %g\n'
           % ((SIM_F_UT,) + SIM_B_UT + (", ".join("%g" % x for row in SIM_S for x in row), SIM_NOISE_UT)))
SIM_TUMBLE = 'scenario = "tumble"\nseed_bias = false'


def det3(m):
    return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))


class Daemon(unittest.TestCase):
    def test_guided_calibration_on_the_tumbling_simulator(self):
        d = harness.Daemon(sim=SIM_TUMBLE, tempcal='file = "cal.toml"', socket_extra=SIM_MAG)
        self.addCleanup(shutil.rmtree, d.dir, True)
        self.addCleanup(d.stop)
        cal = os.path.join(d.dir, "cal.toml")
        with open(cal, "w") as f:
            f.write("[level]\nroll_deg = 1.0\npitch_deg = -0.5\n")
        # No --output: the daemon's [tempcal] file. The tumble covers 80 % of the sphere
        # in about 30 s (drivers/sim/scenario.hpp); 90 s leaves room for a slow machine.
        r = ctl("--socket", d.sock, "mag-calibrate", "--timeout", 90, "--reload", timeout=120)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("Turn the vehicle slowly through all orientations", r.stderr)
        self.assertIn("stopped: coverage reached", r.stderr)
        self.assertIn("model: ellipsoid (hard and soft iron)", r.stdout)
        self.assertIn("its other sections kept", r.stderr)
        self.assertIn("reloaded", r.stderr)
        n = int(r.stdout.split("samples ")[1].split(",")[0])
        self.assertGreaterEqual(n, 100)
        doc = load(cal)
        self.assertEqual(doc["level"], {"roll_deg": 1.0, "pitch_deg": -0.5})
        mag = doc["mag"]
        # The bounds of the uniform directions (above) with the sim's noise and rounding,
        # twice for the tumble's uneven sampling of the sphere (denser where its spiral
        # turns, at the poles of the body's x axis).
        sigma = math.hypot(SIM_NOISE_UT, 100.0 / 1090.0 / math.sqrt(12))
        k = det3(SIM_S) ** (1 / 3)
        w_true = [[k * x for x in row] for row in inverse3(SIM_S)]
        norm_s = math.sqrt(sum(x * x for row in SIM_S for x in row)) / k
        b_bound = 2 * 5 * sigma * math.sqrt(3 / n) * norm_s
        w_bound = 2 * 5 * sigma / (SIM_F_UT * k) * math.sqrt(15 / n)
        for i in range(3):
            self.assertAlmostEqual(mag["offset_uT"][i], SIM_B_UT[i], delta=b_bound,
                                   msg="offset_uT[%d] %s" % (i, r.stdout))
            for j in range(3):
                self.assertAlmostEqual(mag["soft_iron"][i][j], w_true[i][j], delta=w_bound,
                                       msg="soft_iron[%d][%d] %s" % (i, j, r.stdout))
        self.assertAlmostEqual(mag["field_uT"], SIM_F_UT * k, delta=SIM_F_UT * k * w_bound * 2)
        # W S = det(S)^(1/3) I: a fit that dropped the soft iron (W = I) leaves S's 4 % cross
        # terms, one with the wrong sign flips them.
        ws = [[sum(mag["soft_iron"][i][m] * SIM_S[m][j] for m in range(3)) / k for j in range(3)]
              for i in range(3)]
        for i in range(3):
            for j in range(3):
                self.assertAlmostEqual(ws[i][j], 1.0 if i == j else 0.0, delta=3 * w_bound)
        st = d.stats()["tempcal"]
        self.assertTrue(st["loaded"])
        self.assertEqual(os.path.realpath(st["file"]), os.path.realpath(cal))
        self.assertEqual(st["mag"], {"offset_uT": mag["offset_uT"], "soft_iron": mag["soft_iron"]})
        self.assertEqual(st["level"], {"roll_deg": 1.0, "pitch_deg": -0.5})

    def test_tilting_alone_times_out_and_the_fit_refuses_writing_nothing(self):
        # Roll and pitch sines of 30 deg at yaw 0: the field's directions stay in a cap
        # about 40 deg wide, some 12 of the 100 cells, below the 35 % of any fit.
        d = harness.Daemon(sim='scenario = "tilt"\ntilt_period_s = 4\nseed_bias = false',
                           tempcal='file = "cal.toml"', socket_extra=SIM_MAG)
        self.addCleanup(shutil.rmtree, d.dir, True)
        self.addCleanup(d.stop)
        cal = os.path.join(d.dir, "cal.toml")
        old = "# a unit's trim\n[level]\nroll_deg = 1.0\npitch_deg = 0.0\n"
        with open(cal, "w") as f:
            f.write(old)
        r = ctl("--socket", d.sock, "mag-calibrate", "--timeout", 5, "--reload", timeout=30)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertIn("stopped: maximum duration reached", r.stderr)
        self.assertIn("cannot fit: coverage", r.stderr)
        self.assertIn("cal.toml not written", r.stderr)
        self.assertEqual(slurp(cal), old)
        self.assertIsNone(d.stats()["tempcal"]["mag"])

    def test_a_daemon_without_a_magnetometer_refuses_and_writes_nothing(self):
        d = harness.Daemon(sim=SIM_TUMBLE, tempcal='file = "cal.toml"')
        self.addCleanup(shutil.rmtree, d.dir, True)
        self.addCleanup(d.stop)
        cal = os.path.join(d.dir, "cal.toml")
        r = ctl("--socket", d.sock, "mag-calibrate", "--timeout", 5, timeout=30)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertIn("the daemon runs no magnetometer", r.stderr)
        self.assertIn("cal.toml not written", r.stderr)
        self.assertFalse(os.path.exists(cal))
        self.assertIsNone(d.stats()["tempcal"]["mag"])

    def test_no_daemon(self):
        r = ctl("--socket", "/nonexistent/attituded.sock", "mag-calibrate", "--output",
                os.path.join(tempfile.gettempdir(), "never.toml"))
        self.assertEqual(r.returncode, 3, r.stderr)


if __name__ == "__main__":
    unittest.main()
