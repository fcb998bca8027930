# SPDX-License-Identifier: GPL-2.0-or-later
"""Progress of :func:`fdem.run`: steps, simulated time, wall time, ETA and the energy balance.

``progress=None`` (the default) reports only when stdout is a terminal, so tests and logs stay
quiet; True reports anyway: a tqdm bar on a terminal, else one plain line at most every
``PLAIN_INTERVAL`` seconds and at the end. The balance is total + dissipated - boundary work of
:func:`fdem.energy` (constant for a closed run), when the scene tracks energy: the caller gives
it (``balance``), so that this module imports nothing of the package.
"""
import sys
import time

__all__ = ["reporter"]

#: seconds between plain progress lines
PLAIN_INTERVAL = 10.0
#: the run is stepped in at most this many parts between reports
PARTS = 200


def reporter(progress, steps, balance):
    """The reporter for a run of ``steps`` steps: quiet, a tqdm bar or plain lines; ``balance()``
    gives the energy balance to show, or None where there is none."""
    if progress is None:
        progress = sys.stdout.isatty()
    if progress not in (True, False):
        raise ValueError(f"progress must be True, False or None (on at a terminal), got {progress!r}")
    if not progress or steps == 0:
        return _Quiet()
    return _Bar(steps, balance) if sys.stdout.isatty() else _Lines(steps, balance)


def _status(balance):
    from yade import O
    value = balance()
    return f"t = {O.time:.6g} s" + ("" if value is None else f", energy balance {value:.6g} J/m")


class _Quiet:
    def parts(self, n):
        return [n] if n else []

    def update(self, n):
        pass

    def close(self):
        pass


class _Lines(_Quiet):
    def __init__(self, steps, balance):
        self.steps, self.done, self.balance = steps, 0, balance
        self.stride = max(1, steps // PARTS)
        self.start = self.last = time.perf_counter()

    def parts(self, n):
        return [min(self.stride, n - k) for k in range(0, n, self.stride)]

    def update(self, n):
        self.done += n
        now = time.perf_counter()
        if now - self.last >= PLAIN_INTERVAL or self.done == self.steps:
            self.last = now
            wall = now - self.start
            eta = wall * (self.steps - self.done) / self.done
            print(f"[fdem.run] step {self.done}/{self.steps}, {_status(self.balance)}, wall {wall:.1f} s, ETA {eta:.1f} s",
                  flush=True)


class _Bar(_Lines):
    def __init__(self, steps, balance):
        from tqdm import tqdm
        super().__init__(steps, balance)
        self.bar = tqdm(total=steps, unit="step", desc="fdem.run")

    def update(self, n):
        self.done += n
        self.bar.update(n)
        self.bar.set_postfix_str(_status(self.balance), refresh=False)

    def close(self):
        self.bar.close()
