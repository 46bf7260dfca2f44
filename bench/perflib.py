# SPDX-License-Identifier: MIT
"""Shared helpers of the bench/ scripts (Python 3 standard library only).

Finding the binaries, the machine line printed above every figure, starting attituded
on its simulator with a temporary config, reading its STATS, and its CPU time and peak
RSS from /proc.
"""
import datetime
import json
import os
import shutil
import socket
import subprocess
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# The shared data sets (BROAD, MPU-6050 recordings): ../shared/datasets beside the
# clone, or $ATT_DATASETS. A script whose data is absent exits 77 (CTest: skipped).
DATASETS = os.environ.get("ATT_DATASETS") or os.path.join(REPO, "..", "shared", "datasets")
EXIT_SKIPPED = 77
CLK_TCK = os.sysconf("SC_CLK_TCK")  # /proc/PID/stat time unit, ticks/s


def add_build_arg(parser):
    parser.add_argument("--build", default=os.path.join(REPO, "build-perf"),
                        help="CMake build tree with the binaries (default: build-perf)")


def tool(build, env, *rel):
    """Path of a built binary: $env when set, else build/rel...; exits when missing."""
    path = os.environ.get(env) or os.path.join(build, *rel)
    if not os.access(path, os.X_OK):
        raise SystemExit("%s: not built (%s); cmake --build %s" % (path, env, build))
    return path


def attituded(build):
    return tool(build, "ATTITUDED", "daemon", "attituded", "attituded")


def attitudectl(build):
    return tool(build, "ATTITUDECTL", "tools", "attitudectl", "attitudectl")


def machine_line():
    model = "?"
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=False).stdout
        for line in out.splitlines():
            if line.startswith("Model name:"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    commit = subprocess.run(["git", "-C", REPO, "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True, check=False).stdout.strip() or "?"
    load = os.getloadavg()
    return "# machine: %s, %d CPUs, kernel %s; date %s; commit %s; load average %.2f" % (
        model, os.cpu_count(), os.uname().release,
        datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"), commit, load[0])


def percentile(sorted_values, q):
    """Nearest-rank quantile q in [0, 1] of an ascending list."""
    if not sorted_values:
        return float("nan")
    k = max(0, min(len(sorted_values) - 1, int(-(-q * len(sorted_values) // 1)) - 1))
    return sorted_values[k]


DAEMON_CONFIG = """
[sensor]
driver = "sim"
fifo = {fifo}
[sensor.sim]
scenario = "rest"
roll_deg = 10.0
pitch_deg = -5.0
[loop]
rate_hz = {rate_hz}
priority = {priority}
[tempcal]
[can]
enabled = false
[socket]
path = "{sock}"
"""


class Daemon:
    """attituded on its simulator, own config and socket in a temp dir."""

    def __init__(self, binary, rate_hz=200, priority=50, process_priority=0, fifo=True,
                 extra=""):
        self.dir = tempfile.mkdtemp(prefix="attituded-bench-")
        self.sock = os.path.join(self.dir, "attituded.sock")
        self.config = os.path.join(self.dir, "attituded.toml")
        with open(self.config, "w") as f:
            f.write(DAEMON_CONFIG.format(rate_hz=rate_hz, priority=priority, sock=self.sock,
                                         fifo="true" if fifo else "false") + extra)
        self.log_path = os.path.join(self.dir, "attituded.log")
        self.log = open(self.log_path, "w")
        # process_priority > 0: the whole process (so the I/O thread) starts SCHED_FIFO at
        # that priority, under the loop's own `priority` (chrt execs: same PID).
        prefix = ["chrt", "-f", str(process_priority)] if process_priority > 0 else []
        self.proc = subprocess.Popen(prefix + [binary, "--config", self.config], stdout=self.log,
                                     stderr=subprocess.STDOUT)
        end = time.monotonic() + 10
        while not os.path.exists(self.sock):
            if self.proc.poll() is not None or time.monotonic() > end:
                self.stop()
                raise SystemExit("attituded did not start:\n" + self.log_text())
            time.sleep(0.02)

    def request(self, cmd, cls):
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        s.settimeout(5)
        s.connect(self.sock)
        s.sendall((json.dumps(cmd) + "\n").encode())
        buf = b""
        try:
            while True:
                while b"\n" in buf:
                    line, buf = buf.split(b"\n", 1)
                    m = json.loads(line)
                    if m.get("class") == cls:
                        return m
                chunk = s.recv(1 << 16)
                if not chunk:
                    raise SystemExit("attituded closed the connection before %s" % cls)
                buf += chunk
        finally:
            s.close()

    def stats(self):
        return self.request({"cmd": "stats"}, "STATS")

    def cpu_s(self):
        """utime + stime of the whole process, s."""
        with open("/proc/%d/stat" % self.proc.pid) as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / CLK_TCK  # fields 14, 15 of stat(5)

    def thread_cpu_s(self):
        """{thread name: utime + stime, s} of every thread."""
        out = {}
        task = "/proc/%d/task" % self.proc.pid
        for tid in os.listdir(task):
            try:
                with open(os.path.join(task, tid, "stat")) as f:
                    text = f.read()
            except OSError:
                continue
            name = text[text.index("(") + 1:text.rindex(")")]
            fields = text.rsplit(")", 1)[1].split()
            out[name] = out.get(name, 0.0) + (int(fields[11]) + int(fields[12])) / CLK_TCK
        return out

    def pss_kib(self):
        """Proportional set size (shared pages split among their users), KiB."""
        with open("/proc/%d/smaps_rollup" % self.proc.pid) as f:
            for line in f:
                if line.startswith("Pss:"):
                    return int(line.split()[1])
        return 0

    def status_kib(self, key):
        with open("/proc/%d/status" % self.proc.pid) as f:
            for line in f:
                if line.startswith(key + ":"):
                    return int(line.split()[1])
        return 0

    def log_text(self):
        if not self.log.closed:
            self.log.flush()
        with open(self.log_path) as f:
            return f.read()

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if not self.log.closed:
            self.log.close()
        shutil.rmtree(self.dir, ignore_errors=True)
        return self.proc.returncode
