"""The machine, the versions, the date and the load, recorded with the data (machine.json).

The machine is shared: the load average is sampled at the start and end of every part,
and every median and ratio the bench quotes is measured in the same bench run.
"""
import datetime
import json
import os
import platform
import subprocess

from .. import engines
from ..paths import PYTHON


def loadavg():
    """(1, 5, 15)-minute load averages."""
    try:
        return [float(x) for x in open("/proc/loadavg").read().split()[:3]]
    except OSError:
        return list(os.getloadavg())


def _cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def _mem_total_gb():
    try:
        for line in open("/proc/meminfo"):
            if line.startswith("MemTotal"):
                return round(int(line.split()[1]) / 2 ** 20, 1)
    except OSError:
        pass
    return None


def _debian_version(pkg):
    try:
        p = subprocess.run(["dpkg-query", "-W", "-f=${Version}", pkg], capture_output=True,
                           text=True, timeout=10)
        return p.stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        return None


def _uptime():
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""


def describe():
    """The machine record: host, CPU, memory, OS, versions of every tool the bench uses."""
    import matplotlib
    import numpy
    import pandas
    import scipy
    versions = {"python": platform.python_version(), "numpy": numpy.__version__,
                "scipy": scipy.__version__, "pandas": pandas.__version__,
                "matplotlib": matplotlib.__version__, "interpreter": PYTHON}
    for name, eng in engines.REGISTRY.items():
        why = eng.unavailable()
        try:
            versions[name] = why and f"unavailable: {why}" or eng.version()
        except Exception as e:  # an engine that cannot even print its version
            versions[name] = f"error: {e}"
    for pkg in ("python3-siconos", "yade", "g++", "hyperfine"):
        versions[f"deb:{pkg}"] = _debian_version(pkg)
    try:
        import siconos
        versions["siconos"] = getattr(siconos, "__version__", None) or versions["deb:python3-siconos"]
    except ImportError:
        versions["siconos"] = None
    os_name = ""
    try:
        os_name = dict(line.rstrip().split("=", 1) for line in open("/etc/os-release")
                       if "=" in line).get("PRETTY_NAME", "").strip('"')
    except OSError:
        pass
    return {
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "host": platform.node(), "cpu": _cpu_model(), "cpus": os.cpu_count(),
        "memory_gb": _mem_total_gb(), "os": os_name, "kernel": platform.release(),
        "versions": versions, "uptime_at_start": _uptime(), "load_at_start": loadavg(),
    }


class Recorder:
    """machine.json: the description, then the load at the start and end of each part."""

    def __init__(self, path):
        self.path = path
        self.data = describe()
        self.data["parts"] = {}
        self.save()

    def part(self, name, event, **extra):
        rec = self.data["parts"].setdefault(name, {})
        rec[f"load_{event}"] = loadavg()
        rec[f"time_{event}"] = datetime.datetime.now(datetime.timezone.utc).isoformat(
            timespec="seconds")
        rec.update(extra)
        self.save()

    def finish(self, **extra):
        self.data["uptime_at_end"] = _uptime()
        self.data["load_at_end"] = loadavg()
        self.data.update(extra)
        self.save()

    def save(self):
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.path.write_text(json.dumps(self.data, indent=2) + "\n")
