# SPDX-License-Identifier: GPL-2.0-or-later
"""Checkpoint and resume of a long script run (``--resume`` of the paper scripts).

A run is a sequence of named cases (one per friction, per contact model, ...), each a scene
stepped in chunks. The script builds a case's scene as usual, asks :meth:`Run.start` for a saved
state (None: start afresh) and calls :meth:`Run.boundary` with its state (a picklable dict: the
recorded series, counters, ...) after each chunk, then :meth:`Run.finish` with the case's result.

Every :data:`SPAN` steps a boundary is a *reset point*: the scene goes through YADE's binary
save and load in memory (``O.saveTmp``/``O.loadTmp``), which is what a resumed run's load does.
A load is not neutral: the collider's bounds are not saved, so the loaded collider runs at other
steps, orders the interactions otherwise and with them the sums of the forces (a round-off
difference after ~30 steps of the rock mass). Passing through the same load at the same steps,
a resumed run follows the uninterrupted one bit for bit. The reset points are counted in steps,
not wall time, so every run has the same ones.

At a reset point the scene and the pickled state stay in memory; they go to ``OUT/checkpoint/``
every :data:`INTERVAL` seconds of wall time (``FDEM_CHECKPOINT_INTERVAL`` overrides it) and at
SIGTERM or SIGINT, after which the script exits with status 128 + the signal. Writing is atomic:
the scene goes to a new file, then the state naming it replaces ``state.pkl`` (``os.replace``), and
only then is the previous scene file removed, so a kill at any moment leaves a usable checkpoint.
A checkpoint holds the script's name, a hash of its code (the script, the fdem package and the
plugin library), the arguments that define the result, the finished cases' results, and for the
case under way its state, the scene file, the engines' timing counters and the Python and numpy
random states. :class:`CheckpointError` refuses a missing checkpoint or one of another script,
code or arguments, naming what differs, and deletes nothing.
"""
import glob
import hashlib
import os
import pickle
import random
import signal
import sys
import time

import numpy as np

__all__ = ["Run", "CheckpointError", "SPAN", "INTERVAL", "code_version", "add_option", "from_args"]

#: Steps between reset points (a load costs ~70 steps of the paper scenes: ~3 %).
SPAN = 2000
#: Seconds of wall time between checkpoint writes.
INTERVAL = 180.0
FORMAT = 1
_MARK = "fdem-checkpoint"
_PACKAGE = os.path.dirname(os.path.realpath(__file__))


class CheckpointError(RuntimeError):
    """A checkpoint that cannot be resumed (missing, another script, code or arguments)."""


def _plugin_library():
    """The plugin library this process has loaded (from /proc/self/maps), or None."""
    try:
        with open("/proc/self/maps") as f:
            for line in f:
                if line.rstrip().endswith("libyade_fdem.so"):
                    return line.split(None, 5)[5].strip()
    except OSError:
        pass
    return None


def code_version(script):
    """sha256 of the script, the fdem package's sources and the plugin library: what computes the
    result."""
    h = hashlib.sha256()
    paths = [script] + sorted(glob.glob(os.path.join(_PACKAGE, "**", "*.py"), recursive=True))
    library = _plugin_library()
    for path in paths + ([library] if library else []):
        h.update(os.path.relpath(path, _PACKAGE).encode() if path != script else b"script")
        with open(path, "rb") as f:
            h.update(f.read())
    return h.hexdigest()


class Run:
    """The checkpoints of one run of ``script`` writing into ``out``: ``arguments`` (a dict of
    plain values) are the options that define its result; ``resume`` continues from
    ``OUT/checkpoint`` (CheckpointError if there is none or it does not match), else the run starts
    afresh and overwrites it at its first write."""

    def __init__(self, out, arguments, resume=False, script=None, span=SPAN, interval=None):
        from yade import O
        self.O = O
        self.dir = os.path.join(out, "checkpoint")
        self.path = os.path.join(self.dir, "state.pkl")
        self.script = os.path.abspath(script or sys.argv[0])
        self.identity = {"format": FORMAT, "script": os.path.basename(self.script),
                         "version": code_version(self.script), "arguments": dict(arguments), "span": int(span)}
        self.span = int(span)
        self.interval = float(os.environ.get("FDEM_CHECKPOINT_INTERVAL", INTERVAL) if interval is None else interval)
        self.done, self.current, self.snapshot = {}, None, None
        self.key, self.last_reset, self.writes = None, 0, 0
        if resume:
            saved = self._read()
            self.done, self.current = saved["done"], saved["current"]
        self.last_write = time.monotonic()
        self._writing, self._signal = False, None
        self._previous = {s: signal.signal(s, self._on_signal) for s in (signal.SIGTERM, signal.SIGINT)}

    # --- the script's side ------------------------------------------------------------------
    def finished(self, key):
        """The result :meth:`finish` recorded for case ``key``, or None."""
        return self.done.get(key)

    def start(self, key):
        """Begin case ``key`` on the scene just built: its saved state if the checkpoint stopped in
        it (the scene, engine timings and random states are then restored), else None."""
        O = self.O
        self.key, self.snapshot = key, None
        cur = self.current
        if cur is None or cur["key"] != key:
            self.last_reset = O.iter
            return None
        self._writing = True  # a signal waits until the checkpoint is taken over
        O.load(os.path.join(self.dir, cur["scene"]))
        O.saveTmp(_MARK, quiet=True)  # what a write before the next reset point saves
        self._set_engine_times(cur["engine_times"])
        random.setstate(cur["random"])
        np.random.set_state(cur["numpy_random"])
        self.last_reset = O.iter
        self.snapshot = {k: v for k, v in cur.items() if k != "scene"}
        self.current = None
        self._writing = False
        if self._signal is not None:
            self._write()
        print(f"resumed {key} at step {O.iter} (t = {O.time:.6g} s) from {self.dir}", flush=True)
        return pickle.loads(cur["state"])

    def boundary(self, state):
        """Call after each chunk of steps, with the case's state: a reset point every SPAN steps,
        a checkpoint write every INTERVAL seconds."""
        O = self.O
        if O.iter - self.last_reset < self.span:
            return
        self._writing = True  # a signal now waits: the scene in memory and the snapshot change together
        times = self._engine_times()
        O.saveTmp(_MARK, quiet=True)
        O.loadTmp(_MARK, quiet=True)
        self._set_engine_times(times)
        self.last_reset = O.iter
        self.snapshot = {"key": self.key, "state": pickle.dumps(state), "iter": O.iter, "engine_times": times,
                         "random": random.getstate(), "numpy_random": np.random.get_state()}
        self._writing = False
        if self._signal is not None or time.monotonic() - self.last_write >= self.interval:
            self._write()  # exits after writing if a signal came

    def finish(self, key, result):
        """Record case ``key``'s (picklable) ``result``; written with the next checkpoint."""
        self.done[key] = result
        self.key = self.snapshot = None
        self._write()

    def close(self):
        """Restore the signal handlers (the checkpoint stays: a --resume of a finished run
        redraws its figures from the recorded results)."""
        for s, h in self._previous.items():
            signal.signal(s, h)

    # --- files --------------------------------------------------------------------------------
    def _read(self):
        if not os.path.exists(self.path):
            raise CheckpointError(f"--resume: no checkpoint {self.path} (nothing to resume: run without --resume)")
        try:
            with open(self.path, "rb") as f:
                saved = pickle.load(f)
        except Exception as e:  # noqa: BLE001 -- any unreadable file gets the same answer
            raise CheckpointError(f"--resume: {self.path} is not a readable checkpoint ({e})") from None
        for field in ("format", "script", "version", "span", "arguments"):
            mine, theirs = self.identity[field], saved.get("identity", {}).get(field)
            if mine != theirs:
                what = {"version": "code version (script, fdem package or plugin changed since)"}.get(field, field)
                raise CheckpointError(f"--resume: {self.path} is a checkpoint of another {what}: "
                                      f"it has {theirs!r}, this run {mine!r}; it is left as it is "
                                      "(rerun with its arguments, or without --resume to start afresh)")
        return saved

    def _write(self):
        """Write the finished results and the last reset point's snapshot, atomically."""
        O = self.O
        self._writing = True
        try:
            os.makedirs(self.dir, exist_ok=True)
            current = self.current  # a resumed case not started yet keeps its checkpoint
            if self.snapshot is not None:
                scene = f"scene-{os.getpid()}-{self.writes}.yade"
                self.writes += 1
                tmp = os.path.join(self.dir, scene + ".tmp")
                O.tmpToFile(_MARK, tmp)  # the binary O.load reads (its Python argument names are swapped)
                os.replace(tmp, os.path.join(self.dir, scene))
                current = dict(self.snapshot, scene=scene)
            tmp = self.path + ".tmp"
            with open(tmp, "wb") as f:
                pickle.dump({"identity": self.identity, "done": self.done, "current": current}, f)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, self.path)
            keep = current["scene"] if current else None
            for old in glob.glob(os.path.join(self.dir, "scene-*.yade")):
                if os.path.basename(old) != keep:
                    os.remove(old)
            self.last_write = time.monotonic()
        finally:
            self._writing = False
        if self._signal is not None:
            self._exit()

    def _on_signal(self, signum, frame):
        self._signal = signum
        if not self._writing:  # else the reset point or the write under way exits when it is done
            self._write()

    def _exit(self):
        where = f"{self.key} at step {self.snapshot['iter']}" if self.snapshot else "the start of the current case"
        print(f"\n{signal.Signals(self._signal).name}: checkpoint written ({where}) in {self.dir}; "
              "continue with the same arguments and --resume", file=sys.stderr, flush=True)
        raise SystemExit(128 + self._signal)

    # --- engine timing (not saved by YADE) ------------------------------------------------------
    def _engine_times(self):
        return [(e.execTime, e.execCount) for e in self.O.engines]

    def _set_engine_times(self, times):
        for e, (t, n) in zip(self.O.engines, times):
            e.execTime, e.execCount = t, n


def add_option(parser):
    """Add ``--resume`` to a script's parser (:func:`fdem.harness.parser`)."""
    parser.add_argument("--resume", action="store_true",
                        help="continue from the checkpoint in OUT/checkpoint (same arguments)")
    return parser


def from_args(args, ignore=("out", "resume"), **kw):
    """The :class:`Run` of a script's parsed ``args``: every option but ``ignore`` defines the result."""
    arguments = {k: v for k, v in sorted(vars(args).items()) if k not in ignore}
    try:
        return Run(args.out, arguments, resume=args.resume, **kw)
    except CheckpointError as e:
        raise SystemExit(f"error: {e}") from None
