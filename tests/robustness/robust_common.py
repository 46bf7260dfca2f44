"""Shared helpers of the robustness tests: start attituded with a custom command prefix
and environment (unprivileged user, fake NOTIFY_SOCKET), /proc sampling.

Reuses the integration harness (tests/daemon/integration) for the config template and
the line client; standard library only.
"""
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "daemon", "integration"))
import attituded_harness as harness  # noqa: E402
from attituded_harness import ATTITUDECTL, ATTITUDED, BASE_CONFIG, Client  # noqa: E402,F401


def is_root():
    return os.geteuid() == 0


class Daemon(harness.Daemon):
    """attituded on the simulator, in its own directory, started as `prefix + [attituded]`
    (e.g. setpriv to another user, or a shell that sets WATCHDOG_PID); the harness's
    client, stats, stop, log and /proc helpers."""

    def __init__(self, sim='scenario = "rest"', rate_hz=200, priority=None, tempcal="", socket_extra="",
                 max_clients=32, prefix=(), env=None, directory=None, wait_socket=True):
        self.dir = directory or tempfile.mkdtemp(prefix="attituded-rb-")
        self.sock = os.path.join(self.dir, "attituded.sock")
        self.config = os.path.join(self.dir, "attituded.toml")
        # priority None: the harness's choice (SCHED_FIFO 50 where permitted, as in production).
        prio = harness.LOOP_PRIORITY if priority is None else priority
        with open(self.config, "w") as f:
            f.write(BASE_CONFIG.format(sim=sim, rate_hz=rate_hz, priority=prio, filter="", tempcal=tempcal,
                                       sock=self.sock, max_clients=max_clients, socket=socket_extra))
        os.chmod(self.config, 0o644)
        self.log_path = os.path.join(self.dir, "attituded.log")
        self.log = open(self.log_path, "w")
        self.witness = harness.StallWitness(prio)
        full_env = dict(os.environ)
        full_env.update(env or {})
        self.proc = subprocess.Popen(list(prefix) + [ATTITUDED, "--config", self.config], stdout=self.log,
                                     stderr=subprocess.STDOUT, env=full_env)
        if wait_socket:
            try:
                self.wait_socket()
            except BaseException:
                self.stop(timeout=2)
                raise

    def attitude(self, timeout=10.0):
        """ATTITUDE of a fresh client; before the first sample the daemon answers ERROR
        "no attitude yet" (slow under sanitizers), so ask again until the loop runs."""
        c = self.client()
        try:
            end = time.monotonic() + timeout
            while True:
                c.send({"cmd": "get"})
                m = c.next()
                while m["class"] not in ("ATTITUDE", "ERROR"):
                    m = c.next()
                if m["class"] == "ATTITUDE" or time.monotonic() > end:
                    return m
                time.sleep(0.05)
        finally:
            c.close()

    def wait_socket(self, timeout=10.0):
        end = time.monotonic() + timeout
        while not os.path.exists(self.sock):
            if self.proc.poll() is not None:
                raise RuntimeError("attituded exited with %d:\n%s" % (self.proc.returncode, self.log_text()))
            if time.monotonic() > end:
                raise RuntimeError("attituded did not create its socket in %g s:\n%s" % (timeout, self.log_text()))
            time.sleep(0.02)
